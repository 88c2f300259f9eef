/* One SQL connection, to SQLite or to PostgreSQL, as store.c uses it:
 * statements with '?' placeholders (or '?N' for the N-th value), values
 * bound from db_arg, and the rows of a result read back in memory. The
 * store's logic is written once over this; what differs between the two
 * engines (placeholder syntax, transactions, how values travel) is inside
 * db_sqlite.c and db_pg.c, chosen by one table of functions (db.c).
 *
 * Not thread-safe: the store serializes all calls with its own mutex. */
#ifndef MSCD_DB_H
#define MSCD_DB_H

#include <stddef.h>

#include "msc/error.h"

typedef enum db_kind { DB_SQLITE = 0, DB_PG = 1 } db_kind;

typedef struct db db;

/* One value for a placeholder, in order. */
typedef struct db_arg {
    enum { DB_ARG_INT, DB_ARG_REAL, DB_ARG_TEXT } type;
    long long i;
    double d;
    const char *t; /* NULL binds SQL NULL */
} db_arg;

db_arg db_int(long long v);
db_arg db_real(double v);
db_arg db_text(const char *v);

/* One cell of a result row. PostgreSQL's come as text and are converted on
 * reading; SQLite's keep their storage type. */
typedef struct db_cell {
    enum { DB_NULL, DB_CELL_INT, DB_CELL_REAL, DB_CELL_TEXT } type;
    long long i;
    double d;
    char *t;
} db_cell;

/* The rows of a query, all read: results here are a few dozen rows. */
typedef struct db_rows {
    int n, cols;
    db_cell *cells; /* n * cols, row-major */
} db_rows;

/* Text of the cell at (row, col): "" for NULL. */
const char *db_get_text(const db_rows *r, int row, int col);
long long db_get_int(const db_rows *r, int row, int col);
double db_get_real(const db_rows *r, int row, int col);
int db_is_null(const db_rows *r, int row, int col);
void db_rows_free(db_rows *r);

/* Opens SQLite (a file path, created if missing; WAL, synchronous=FULL,
 * foreign keys on). */
int db_open_sqlite(const char *path, db **out, msc_err *err);
/* Opens PostgreSQL: a libpq connection string or postgresql:// URI. The
 * message names the server's complaint, never the password. */
int db_open_pg(const char *conninfo, db **out, msc_err *err);
void db_close(db *d);

db_kind db_kind_of(const db *d);

/* Runs one or more statements without values or rows (schema, BEGIN). */
int db_exec(db *d, const char *sql, msc_err *err);
/* Runs one statement with n values. rows (may be NULL: rows dropped) gets
 * what it returned, *changes (may be NULL) how many rows it changed. what:
 * named in the message of a failure. */
int db_query(db *d, const char *sql, const db_arg *a, size_t n,
             db_rows *rows, int *changes, const char *what, msc_err *err);

/* A transaction that writes: SQLite takes its write lock at once (BEGIN
 * IMMEDIATE), so two writers never deadlock on an upgrade. */
int db_begin(db *d, msc_err *err);
/* COMMIT when rc is MSC_OK, else ROLLBACK; returns rc, or the commit's
 * failure. */
int db_end(db *d, int rc, msc_err *err);

/* Internal: what each engine provides (db.c dispatches). */
typedef struct db_ops {
    int (*exec)(db *d, const char *sql, msc_err *err);
    int (*query)(db *d, const char *sql, const db_arg *a, size_t n,
                 db_rows *rows, int *changes, const char *what,
                 msc_err *err);
    const char *begin_sql;
    void (*close)(db *d);
} db_ops;

struct db {
    const db_ops *ops;
    db_kind kind;
};

/* For the engines: a result of n rows and cols columns, all NULL. */
int db_rows_alloc(db_rows *r, int n, int cols, msc_err *err);

#endif
