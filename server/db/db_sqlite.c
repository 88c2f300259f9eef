/* db.h on SQLite: one sqlite3 handle. Statements are prepared per call:
 * calls are rare next to the work of a job, so a statement cache would buy
 * nothing. Cells keep SQLite's storage type, so a REAL comes back with all
 * its bits. */
#include "db/db.h"

#include <sqlite3.h>
#include <stdlib.h>
#include <string.h>

typedef struct db_sqlite {
    db base; /* first: a db_sqlite is a db */
    sqlite3 *h;
} db_sqlite;

static sqlite3 *handle(db *d)
{
    return ((db_sqlite *)d)->h;
}

static int sq_exec(db *d, const char *sql, msc_err *err)
{
    char *msg = NULL;
    if (sqlite3_exec(handle(d), sql, NULL, NULL, &msg) == SQLITE_OK)
        return MSC_OK;
    int rc = msc_fail(err, MSC_EINTERNAL, "database: %s", msg ? msg : "?");
    sqlite3_free(msg);
    return rc;
}

static int sq_fail(db *d, msc_err *err, const char *what)
{
    return msc_fail(err, MSC_EINTERNAL, "database: %s: %s", what,
                    sqlite3_errmsg(handle(d)));
}

static void bind_all(sqlite3_stmt *st, const db_arg *a, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        int col = (int)k + 1;
        if (a[k].type == DB_ARG_INT)
            sqlite3_bind_int64(st, col, a[k].i);
        else if (a[k].type == DB_ARG_REAL)
            sqlite3_bind_double(st, col, a[k].d);
        else if (a[k].t)
            sqlite3_bind_text(st, col, a[k].t, -1, SQLITE_STATIC);
        else
            sqlite3_bind_null(st, col);
    }
}

/* The current row of st into row r of out (which has room). */
static int read_row(sqlite3_stmt *st, db_cell *row, int cols, msc_err *err)
{
    for (int c = 0; c < cols; c++) {
        db_cell *x = &row[c];
        switch (sqlite3_column_type(st, c)) {
        case SQLITE_INTEGER:
            x->type = DB_CELL_INT;
            x->i = sqlite3_column_int64(st, c);
            break;
        case SQLITE_FLOAT:
            x->type = DB_CELL_REAL;
            x->d = sqlite3_column_double(st, c);
            break;
        case SQLITE_NULL:
            x->type = DB_NULL;
            break;
        default: {
            const unsigned char *t = sqlite3_column_text(st, c);
            x->type = DB_CELL_TEXT;
            x->t = strdup(t ? (const char *)t : "");
            if (!x->t)
                return msc_fail(err, MSC_ENOMEM, "no memory for a row");
        }
        }
    }
    return MSC_OK;
}

static int sq_query(db *d, const char *sql, const db_arg *a, size_t n,
                    db_rows *rows, int *changes, const char *what,
                    msc_err *err)
{
    sqlite3_stmt *st;
    if (sqlite3_prepare_v2(handle(d), sql, -1, &st, NULL) != SQLITE_OK)
        return sq_fail(d, err, what);
    bind_all(st, a, n);
    int cols = sqlite3_column_count(st), cap = 0, k = 0, r, rc = MSC_OK;
    db_cell *cells = NULL;
    while ((r = sqlite3_step(st)) == SQLITE_ROW) {
        if (!rows)
            continue;
        if (k == cap) {
            int c = cap ? 2 * cap : 8;
            db_cell *b = realloc(cells, (size_t)c * (size_t)(cols ? cols : 1)
                                            * sizeof *b);
            if (!b) {
                rc = msc_fail(err, MSC_ENOMEM, "no memory for %d rows (%s)",
                              c, what);
                break;
            }
            cells = b;
            cap = c;
        }
        db_cell *row = cells + (size_t)k * (size_t)cols;
        memset(row, 0, (size_t)cols * sizeof *row);
        k++;
        if ((rc = read_row(st, row, cols, err)))
            break;
    }
    if (!rc && r != SQLITE_DONE)
        rc = sq_fail(d, err, what);
    sqlite3_finalize(st);
    if (rows) {
        rows->n = k;
        rows->cols = cols;
        rows->cells = cells;
        if (rc)
            db_rows_free(rows);
    }
    if (changes && !rc)
        *changes = sqlite3_changes(handle(d));
    return rc;
}

static void sq_close(db *d)
{
    if (handle(d))
        sqlite3_close(handle(d));
    free(d);
}

static const db_ops sqlite_ops = {
    .exec = sq_exec,
    .query = sq_query,
    .begin_sql = "BEGIN IMMEDIATE",
    .close = sq_close,
};

int db_open_sqlite(const char *path, db **out, msc_err *err)
{
    *out = NULL;
    db_sqlite *s = calloc(1, sizeof *s);
    if (!s)
        return msc_fail(err, MSC_ENOMEM, "no memory for the database");
    s->base.ops = &sqlite_ops;
    s->base.kind = DB_SQLITE;
    if (sqlite3_open_v2(path, &s->h, SQLITE_OPEN_READWRITE |
                        SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                        NULL) != SQLITE_OK) {
        int rc = msc_fail(err, MSC_EINTERNAL, "cannot open database %s: %s",
                          path, s->h ? sqlite3_errmsg(s->h) : "no memory");
        sq_close(&s->base);
        return rc;
    }
    sqlite3_busy_timeout(s->h, 5000);
    int rc = sq_exec(&s->base, "PRAGMA journal_mode=WAL;"
                     " PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON;", err);
    if (rc) {
        sq_close(&s->base);
        return rc;
    }
    *out = &s->base;
    return MSC_OK;
}
