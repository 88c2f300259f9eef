/* db.h on PostgreSQL, through libpq (the only file that includes it).
 * Values travel as text ('?' becomes $1, $2, ...; PostgreSQL infers each
 * one's type from where it is used); doubles are printed with 17
 * significant digits and PostgreSQL 12+ prints them back shortest-exact,
 * so a REAL makes the round trip with all its bits. A connection the
 * server dropped is re-opened once before a statement fails. Each
 * statement text is prepared once per connection (the first
 * MAX_PREPARED of them) and then only executed: planning the task claim
 * every time was a large part of the database's CPU in a cluster. */
#include "db/db.h"

#include <libpq-fe.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A placeholder number is at most this many digits ($9999). */
#define MAX_ARGS 4096
/* mscd has about 60 distinct statements; any beyond go unprepared. */
#define MAX_PREPARED 128

typedef struct db_pg {
    db base; /* first: a db_pg is a db */
    PGconn *c;
    char *prepared[MAX_PREPARED]; /* mscd's texts; statement k is "sk" */
    int n_prepared;
} db_pg;

static PGconn *conn(db *d)
{
    return ((db_pg *)d)->c;
}

/* The server's message without its trailing newline. */
static const char *pg_msg(PGconn *c, char *buf, size_t n)
{
    snprintf(buf, n, "%s", c ? PQerrorMessage(c) : "no memory");
    size_t l = strlen(buf);
    while (l && (buf[l - 1] == '\n' || buf[l - 1] == ' '))
        buf[--l] = 0;
    return buf;
}

static void forget_prepared(db_pg *p)
{
    for (int k = 0; k < p->n_prepared; k++)
        free(p->prepared[k]);
    p->n_prepared = 0;
}

/* A dropped connection (the server restarted) is re-opened; statements
 * are not retried, the caller's next call finds it whole. A new session
 * has none of the old one's prepared statements. */
static void revive(db *d)
{
    if (PQstatus(conn(d)) == CONNECTION_BAD) {
        PQreset(conn(d));
        forget_prepared((db_pg *)d);
    }
}

/* sql with each '?' (outside quotes) turned into $k, k counting up, and
 * '?N' into $N. *out malloc'ed. */
static int translate(const char *sql, char **out, msc_err *err)
{
    size_t len = strlen(sql);
    char *o = malloc(len * 6 + 1);
    if (!o)
        return msc_fail(err, MSC_ENOMEM, "no memory for a statement");
    int next = 1, quoted = 0;
    size_t k = 0;
    for (size_t i = 0; i < len; i++) {
        char ch = sql[i];
        if (ch == '\'')
            quoted = !quoted;
        if (ch != '?' || quoted) {
            o[k++] = ch;
            continue;
        }
        if (sql[i + 1] >= '0' && sql[i + 1] <= '9') {
            o[k++] = '$'; /* ?N: the digits follow as they are */
            continue;
        }
        if (next > MAX_ARGS) {
            free(o);
            return msc_fail(err, MSC_EINTERNAL, "statement with over %d "
                            "values", MAX_ARGS);
        }
        k += (size_t)sprintf(o + k, "$%d", next++);
    }
    o[k] = 0;
    *out = o;
    return MSC_OK;
}

/* The statement for sql: *prepared = 1 and its name in name (cap bytes)
 * when it is prepared on this connection (on first use, if the table has
 * room), so it needs no translation; else *prepared = 0 and *q its
 * translated text (malloc'ed), to run unprepared. Keyed by mscd's own text,
 * so a prepared statement costs one lookup. A statement the server refuses
 * to prepare fails here with the server's message. */
static int prepare(db_pg *p, const char *sql, int n, char *name, size_t cap,
                   int *prepared, char **q, msc_err *err)
{
    *prepared = 0;
    *q = NULL;
    int k = 0;
    while (k < p->n_prepared && strcmp(p->prepared[k], sql))
        k++;
    snprintf(name, cap, "s%d", k);
    if (k < p->n_prepared) {
        *prepared = 1;
        return MSC_OK;
    }
    int rc = translate(sql, q, err);
    char *copy = rc || k == MAX_PREPARED ? NULL : strdup(sql);
    if (!copy)
        return rc;
    PGresult *r = PQprepare(p->c, name, *q, n, NULL);
    if (PQresultStatus(r) == PGRES_COMMAND_OK) {
        p->prepared[p->n_prepared++] = copy;
        *prepared = 1;
    } else {
        char m[400];
        free(copy);
        rc = msc_fail(err, MSC_EINTERNAL, "%s", pg_msg(p->c, m, sizeof m));
    }
    PQclear(r);
    return rc;
}

static int pg_exec(db *d, const char *sql, msc_err *err)
{
    char m[400];
    revive(d);
    PGresult *r = PQexec(conn(d), sql);
    ExecStatusType s = PQresultStatus(r);
    int rc = MSC_OK;
    if (s != PGRES_COMMAND_OK && s != PGRES_TUPLES_OK)
        rc = msc_fail(err, MSC_EINTERNAL, "database: %s",
                      pg_msg(conn(d), m, sizeof m));
    PQclear(r);
    return rc;
}

/* The text of each value; numbers printed into num (n slots of 32). */
static void values_of(const db_arg *a, size_t n, const char **vals,
                      char (*num)[32])
{
    for (size_t k = 0; k < n; k++) {
        if (a[k].type == DB_ARG_INT) {
            snprintf(num[k], sizeof num[k], "%lld", a[k].i);
            vals[k] = num[k];
        } else if (a[k].type == DB_ARG_REAL) {
            snprintf(num[k], sizeof num[k], "%.17g", a[k].d);
            vals[k] = num[k];
        } else {
            vals[k] = a[k].t;
        }
    }
}

static int read_rows(PGresult *r, db_rows *rows, msc_err *err)
{
    int n = PQntuples(r), cols = PQnfields(r);
    int rc = db_rows_alloc(rows, n, cols, err);
    for (int i = 0; !rc && i < n; i++)
        for (int c = 0; !rc && c < cols; c++) {
            if (PQgetisnull(r, i, c))
                continue;
            db_cell *x = &rows->cells[(size_t)i * (size_t)cols + (size_t)c];
            x->type = DB_CELL_TEXT;
            if (!(x->t = strdup(PQgetvalue(r, i, c))))
                rc = msc_fail(err, MSC_ENOMEM, "no memory for a row");
        }
    if (rc)
        db_rows_free(rows);
    return rc;
}

static int pg_query(db *d, const char *sql, const db_arg *a, size_t n,
                    db_rows *rows, int *changes, const char *what,
                    msc_err *err)
{
    if (n > MAX_ARGS)
        return msc_fail(err, MSC_EINTERNAL, "%s: %zu values", what, n);
    const char **vals = calloc(n ? n : 1, sizeof *vals);
    char (*num)[32] = calloc(n ? n : 1, sizeof *num);
    char *q = NULL, name[16], m[400];
    int prepared = 0;
    PGresult *r = NULL;
    int rc = !vals || !num ? msc_fail(err, MSC_ENOMEM, "no memory for a "
                                      "statement")
                           : MSC_OK;
    if (!rc) {
        values_of(a, n, vals, num);
        revive(d);
        rc = prepare((db_pg *)d, sql, (int)n, name, sizeof name, &prepared,
                     &q, err);
        if (rc)
            msc_err_prefix(err, "database: %s", what);
    }
    if (!rc) {
        r = prepared ? PQexecPrepared(conn(d), name, (int)n, vals, NULL, NULL,
                                      0)
                     : PQexecParams(conn(d), q, (int)n, NULL, vals, NULL, NULL,
                                    0);
        ExecStatusType s = PQresultStatus(r);
        if (s != PGRES_COMMAND_OK && s != PGRES_TUPLES_OK)
            rc = msc_fail(err, MSC_EINTERNAL, "database: %s: %s", what,
                          pg_msg(conn(d), m, sizeof m));
    }
    if (!rc && rows)
        rc = read_rows(r, rows, err);
    if (!rc && changes) {
        const char *t = PQcmdTuples(r);
        *changes = *t ? atoi(t) : 0;
    }
    PQclear(r);
    free(q);
    free(vals);
    free(num);
    return rc;
}

static void pg_close(db *d)
{
    if (conn(d))
        PQfinish(conn(d));
    forget_prepared((db_pg *)d);
    free(d);
}

static const db_ops pg_ops = {
    .exec = pg_exec,
    .query = pg_query,
    .begin_sql = "BEGIN",
    .close = pg_close,
};

/* libpq prints server notices (e.g. "relation already exists, skipping")
 * on stderr by default: they are not the daemon's log lines. */
static void quiet(void *arg, const char *message)
{
    (void)arg;
    (void)message;
}

int db_open_pg(const char *conninfo, db **out, msc_err *err)
{
    *out = NULL;
    db_pg *p = calloc(1, sizeof *p);
    if (!p)
        return msc_fail(err, MSC_ENOMEM, "no memory for the database");
    p->base.ops = &pg_ops;
    p->base.kind = DB_PG;
    p->c = PQconnectdb(conninfo);
    if (PQstatus(p->c) != CONNECTION_OK) {
        char m[400];
        int rc = msc_fail(err, MSC_EINPUT, "cannot connect to PostgreSQL: "
                          "%s", pg_msg(p->c, m, sizeof m));
        pg_close(&p->base);
        return rc;
    }
    PQsetNoticeProcessor(p->c, quiet, NULL);
    /* Times are stored as Unix seconds in DOUBLE PRECISION columns, and
     * every statement is short: a lock wait that long is a stuck peer. */
    int rc = pg_exec(&p->base, "SET lock_timeout = '30s';"
                     " SET extra_float_digits = 3", err);
    if (rc) {
        pg_close(&p->base);
        return rc;
    }
    *out = &p->base;
    return MSC_OK;
}
