/* The memo of induced-map prices (Eq. 3): one open-addressing table per pair
 * of shapes, behind one mutex, and a queue for pricing in batches. The
 * matchings themselves run outside the lock. */
#include "path/path_price.h"

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>

#include "msc/dense.h"
#include "msc/result.h"
#include "msc/parallel.h"
#include "util/perm.h"

typedef struct price_slot {
    double D;     /* NAN while queued */
    uint32_t key; /* rank + 1; 0: empty */
} price_slot;

typedef struct price_table {
    price_slot *s; /* cap, a power of two; NULL until first use */
    int cap, n;
} price_table;

typedef struct price_job {
    int k, l;
    int perm[MSC_MAX_EXT];
    double D;
} price_job;

struct msc_prices {
    const msc_profile *const *P;
    int M, ne;
    price_table *t;     /* msc_npairs(M), by msc_pair_index */
    price_job *queue;   /* nq queued, room for capq */
    int nq, capq;
    long matchings;
    pthread_mutex_t mu; /* guards t and matchings */
};

static price_slot *table_find(const price_table *t, uint32_t key)
{
    if (!t->s)
        return NULL;
    uint32_t h = key * 0x9E3779B1u;
    for (uint32_t i = (h ^ h >> 16) & (uint32_t)(t->cap - 1);;
         i = (i + 1) & (uint32_t)(t->cap - 1)) {
        if (t->s[i].key == key)
            return &t->s[i];
        if (!t->s[i].key)
            return NULL;
    }
}

/* Sets the price of key, adding it if new; the table stays at most half
 * full. Returns MSC_OK or MSC_ENOMEM (table unchanged). */
static int table_put(price_table *t, uint32_t key, double D)
{
    price_slot *at = table_find(t, key);
    if (at) {
        at->D = D;
        return MSC_OK;
    }
    if (2 * (t->n + 1) > t->cap) {
        price_table g = {.cap = t->cap ? 2 * t->cap : 16, .n = 0};
        g.s = calloc((size_t)g.cap, sizeof *g.s);
        if (!g.s)
            return MSC_ENOMEM;
        for (int i = 0; i < t->cap; i++)
            if (t->s[i].key)
                table_put(&g, t->s[i].key, t->s[i].D);
        free(t->s);
        *t = g;
    }
    uint32_t h = key * 0x9E3779B1u, i = (h ^ h >> 16) & (uint32_t)(t->cap - 1);
    while (t->s[i].key)
        i = (i + 1) & (uint32_t)(t->cap - 1);
    t->s[i].key = key;
    t->s[i].D = D;
    t->n++;
    return MSC_OK;
}

int msc_prices_new(const msc_profile *const *P, int M, msc_prices **out,
                   msc_err *err)
{
    msc_prices *pm = calloc(1, sizeof *pm);
    if (pm)
        pm->t = calloc((size_t)msc_npairs(M), sizeof *pm->t);
    if (!pm || !pm->t) {
        free(pm);
        *out = NULL;
        return msc_fail(err, MSC_ENOMEM, "path: out of memory for the prices "
                        "of %d shapes", M);
    }
    pm->P = P;
    pm->M = M;
    pm->ne = P[0]->n_ext;
    pthread_mutex_init(&pm->mu, NULL);
    *out = pm;
    return MSC_OK;
}

void msc_prices_free(msc_prices *pm)
{
    if (!pm)
        return;
    for (int p = 0; p < msc_npairs(pm->M); p++)
        free(pm->t[p].s);
    free(pm->t);
    free(pm->queue);
    pthread_mutex_destroy(&pm->mu);
    free(pm);
}

/* Eq. 3 by the Sec. 4.2 matching. */
static int compute_price(const msc_prices *pm, int k, int l, const int *perm,
                         double *D, msc_err *err)
{
    int dense[MSC_MAX_SAMPLES];
    int rc = msc_dense_map(pm->P[k], pm->P[l], perm, dense, D, err);
    if (rc)
        msc_err_prefix(err, "price of the map %d-%d", k, l);
    return rc;
}

static uint32_t key_of(const msc_prices *pm, const int *perm)
{
    return (uint32_t)msc_perm_rank(perm, pm->ne) + 1;
}

int msc_prices_get(msc_prices *pm, int k, int l, const int *perm, double *D,
                   msc_err *err)
{
    price_table *t = &pm->t[msc_pair_index(pm->M, k, l)];
    uint32_t key = key_of(pm, perm);
    pthread_mutex_lock(&pm->mu);
    const price_slot *at = table_find(t, key);
    int known = at && !isnan(at->D);
    if (known)
        *D = at->D;
    pthread_mutex_unlock(&pm->mu);
    if (known)
        return MSC_OK;
    int rc = compute_price(pm, k, l, perm, D, err);
    if (rc)
        return rc;
    pthread_mutex_lock(&pm->mu);
    pm->matchings++;
    rc = table_put(t, key, *D);
    pthread_mutex_unlock(&pm->mu);
    return rc ? msc_fail(err, MSC_ENOMEM, "path: out of memory for prices")
              : MSC_OK;
}

int msc_prices_want(msc_prices *pm, int k, int l, const int *perm,
                    msc_err *err)
{
    price_table *t = &pm->t[msc_pair_index(pm->M, k, l)];
    uint32_t key = key_of(pm, perm);
    if (table_find(t, key))
        return MSC_OK;
    if (pm->nq == pm->capq) {
        int cap = pm->capq ? 2 * pm->capq : 256;
        price_job *q = realloc(pm->queue, (size_t)cap * sizeof *q);
        if (!q)
            return msc_fail(err, MSC_ENOMEM, "path: out of memory for prices");
        pm->queue = q;
        pm->capq = cap;
    }
    if (table_put(t, key, NAN))
        return msc_fail(err, MSC_ENOMEM, "path: out of memory for prices");
    price_job *j = &pm->queue[pm->nq++];
    j->k = k;
    j->l = l;
    for (int i = 0; i < pm->ne; i++)
        j->perm[i] = perm[i];
    return MSC_OK;
}

static int price_job_run(void *ctx, int i, msc_err *err)
{
    msc_prices *pm = ctx;
    price_job *j = &pm->queue[i];
    return compute_price(pm, j->k, j->l, j->perm, &j->D, err);
}

int msc_prices_settle(msc_prices *pm, int nthreads, msc_err *err)
{
    int rc = msc_parallel_for(pm->nq, nthreads, price_job_run, pm,
                              MSC_STAGE_PATH, NULL, err);
    /* On failure the queued keys stay NAN, which msc_prices_get recomputes.
     * Each key is in its table already (msc_prices_want put it there), so
     * setting its price allocates nothing and cannot fail. */
    for (int i = 0; !rc && i < pm->nq; i++) {
        const price_job *j = &pm->queue[i];
        table_put(&pm->t[msc_pair_index(pm->M, j->k, j->l)],
                  key_of(pm, j->perm), j->D);
    }
    if (!rc)
        pm->matchings += pm->nq;
    pm->nq = 0;
    return rc;
}

long msc_prices_matchings(msc_prices *pm)
{
    pthread_mutex_lock(&pm->mu);
    long n = pm->matchings;
    pthread_mutex_unlock(&pm->mu);
    return n;
}
