/* The engine-independent part of db.h: values, result cells, and the
 * dispatch to the engine a connection was opened with. */
#include "db/db.h"

#include <stdlib.h>
#include <string.h>

db_arg db_int(long long v)
{
    return (db_arg){.type = DB_ARG_INT, .i = v};
}

db_arg db_real(double v)
{
    return (db_arg){.type = DB_ARG_REAL, .d = v};
}

db_arg db_text(const char *v)
{
    return (db_arg){.type = DB_ARG_TEXT, .t = v};
}

static const db_cell *cell(const db_rows *r, int row, int col)
{
    static const db_cell null_cell = {.type = DB_NULL};
    if (!r || row < 0 || row >= r->n || col < 0 || col >= r->cols)
        return &null_cell;
    return &r->cells[(size_t)row * (size_t)r->cols + (size_t)col];
}

const char *db_get_text(const db_rows *r, int row, int col)
{
    const db_cell *c = cell(r, row, col);
    return c->type == DB_CELL_TEXT && c->t ? c->t : "";
}

long long db_get_int(const db_rows *r, int row, int col)
{
    const db_cell *c = cell(r, row, col);
    switch (c->type) {
    case DB_CELL_INT: return c->i;
    case DB_CELL_REAL: return (long long)c->d;
    case DB_CELL_TEXT: return c->t ? strtoll(c->t, NULL, 10) : 0;
    default: return 0;
    }
}

double db_get_real(const db_rows *r, int row, int col)
{
    const db_cell *c = cell(r, row, col);
    switch (c->type) {
    case DB_CELL_INT: return (double)c->i;
    case DB_CELL_REAL: return c->d;
    case DB_CELL_TEXT: return c->t ? strtod(c->t, NULL) : 0;
    default: return 0;
    }
}

int db_is_null(const db_rows *r, int row, int col)
{
    return cell(r, row, col)->type == DB_NULL;
}

int db_rows_alloc(db_rows *r, int n, int cols, msc_err *err)
{
    memset(r, 0, sizeof *r);
    size_t k = (size_t)n * (size_t)cols;
    r->cells = calloc(k ? k : 1, sizeof *r->cells);
    if (!r->cells)
        return msc_fail(err, MSC_ENOMEM, "no memory for %d database rows", n);
    r->n = n;
    r->cols = cols;
    return MSC_OK;
}

void db_rows_free(db_rows *r)
{
    if (!r || !r->cells)
        return;
    for (size_t k = 0; k < (size_t)r->n * (size_t)r->cols; k++)
        free(r->cells[k].t);
    free(r->cells);
    memset(r, 0, sizeof *r);
}

void db_close(db *d)
{
    if (d)
        d->ops->close(d);
}

db_kind db_kind_of(const db *d)
{
    return d->kind;
}

int db_exec(db *d, const char *sql, msc_err *err)
{
    return d->ops->exec(d, sql, err);
}

int db_query(db *d, const char *sql, const db_arg *a, size_t n,
             db_rows *rows, int *changes, const char *what, msc_err *err)
{
    if (rows)
        memset(rows, 0, sizeof *rows);
    if (changes)
        *changes = 0;
    return d->ops->query(d, sql, a, n, rows, changes, what, err);
}

int db_begin(db *d, msc_err *err)
{
    return d->ops->exec(d, d->ops->begin_sql, err);
}

int db_end(db *d, int rc, msc_err *err)
{
    msc_err ignored;
    if (rc) {
        d->ops->exec(d, "ROLLBACK", &ignored);
        return rc;
    }
    return d->ops->exec(d, "COMMIT", err);
}
