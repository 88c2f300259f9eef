/* Stage 3 entry point: method names, the checks every solver relies on, and
 * dispatch to dp (Eq. 3 or composed pricing), sequential or exhaustive,
 * which share one memo of Eq. 3 prices. */
#include "msc/path.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "path/path_dp_composed.h"
#include "path/path_impl.h"
#include "util/perm.h"

static const char *const method_names[] = {"dp", "sequential", "exhaustive",
                                           "sync"};

const char *msc_method_name(msc_method m)
{
    if ((int)m < 0 || (int)m > MSC_METHOD_SYNC)
        return "unknown";
    return method_names[m];
}

int msc_method_parse(const char *name, msc_method *out)
{
    for (int m = 0; name && m <= MSC_METHOD_SYNC; m++)
        if (!strcmp(name, method_names[m])) {
            *out = (msc_method)m;
            return 0;
        }
    return -1;
}

static int check_profiles(const msc_profile *const *P, int M, msc_err *err)
{
    for (int m = 0; m < M; m++) {
        if (!P[m] || !P[m]->geo)
            return msc_fail(err, MSC_EINPUT, "path: profile of shape %d is "
                            "missing or has no geodesic matrix", m);
        if (P[m]->n_ext != P[0]->n_ext || P[m]->n_samples != P[0]->n_samples)
            return msc_fail(err, MSC_EINPUT,
                            "path: shape %d has %d extremities and %d samples "
                            "but shape 0 has %d and %d; compute all profiles "
                            "with the same parameters", m, P[m]->n_ext,
                            P[m]->n_samples, P[0]->n_ext, P[0]->n_samples);
    }
    if (P[0]->n_ext < 1 || P[0]->n_ext > MSC_MAX_EXT ||
        P[0]->n_samples < 2 || P[0]->n_samples > MSC_MAX_SAMPLES)
        return msc_fail(err, MSC_EINPUT,
                        "path: profiles have %d extremities and %d samples; "
                        "need 1..%d extremities and 2..%d samples",
                        P[0]->n_ext, P[0]->n_samples, MSC_MAX_EXT,
                        MSC_MAX_SAMPLES);
    return MSC_OK;
}

static int check_graph(const msc_pair_graph *g, int m, int ne, int ns,
                       unsigned char *seen, msc_err *err)
{
    if (g->n < 1 || !g->c)
        return msc_fail(err, MSC_EINPUT, "path: pair graph %d-%d has no "
                        "candidate maps", m, m + 1);
    if (g->n_ext != ne || g->n_samples != ns)
        return msc_fail(err, MSC_EINPUT,
                        "path: pair graph %d-%d was built for %d extremities "
                        "and %d samples, but the profiles have %d and %d",
                        m, m + 1, g->n_ext, g->n_samples, ne, ns);
    for (int j = 0; j < g->n; j++) {
        const msc_candidate *c = &g->c[j];
        if (msc_perm_first_bad(c->map.perm, ne, seen) < ne)
            return msc_fail(err, MSC_EINPUT, "path: candidate %d of pair "
                            "graph %d-%d: extremity map is not a bijection",
                            j, m, m + 1);
        if (!c->dense || msc_perm_first_bad(c->dense, ns, seen) < ns)
            return msc_fail(err, MSC_EINPUT, "path: candidate %d of pair "
                            "graph %d-%d: dense map is missing or not a "
                            "bijection", j, m, m + 1);
        if (!isfinite(c->D) || c->D < 0)
            return msc_fail(err, MSC_EINPUT, "path: candidate %d of pair "
                            "graph %d-%d: distortion %g is not a finite "
                            "non-negative number", j, m, m + 1, c->D);
    }
    return MSC_OK;
}

int msc_path_check(const msc_profile *const *P, const msc_pair_graph *G,
                   int M, msc_err *err)
{
    if (M < 2 || M > MSC_PATH_MAX_SHAPES)
        return msc_fail(err, MSC_EINPUT, "path: %d shapes given; need 2..%d",
                        M, MSC_PATH_MAX_SHAPES);
    if (!P || !G)
        return msc_fail(err, MSC_EINPUT, "path: no profiles or pair graphs");
    int rc = check_profiles(P, M, err);
    if (rc)
        return rc;
    int ne = P[0]->n_ext, ns = P[0]->n_samples;
    unsigned char *seen = malloc((size_t)ns);
    if (!seen)
        return msc_fail(err, MSC_ENOMEM, "path: out of memory");
    for (int m = 0; m < M - 1 && !rc; m++)
        rc = check_graph(&G[m], m, ne, ns, seen, err);
    free(seen);
    return rc;
}

int msc_path_choose(msc_method method, int composed_pricing,
                    const msc_profile *const *P, const msc_pair_graph *G,
                    int M, int nthreads, const msc_progress *prog,
                    int *choice, msc_err *err)
{
    if (method != MSC_METHOD_DP && method != MSC_METHOD_SEQUENTIAL &&
        method != MSC_METHOD_EXHAUSTIVE)
        return msc_fail(err, MSC_EINPUT, "path: method %s does not choose a "
                        "path; use dp, sequential or exhaustive",
                        msc_method_name(method));
    if (nthreads < 1)
        return msc_fail(err, MSC_EINPUT, "path: %d threads; need at least 1",
                        nthreads);
    int rc = msc_path_check(P, G, M, err);
    if (rc)
        return rc;
    if (method == MSC_METHOD_SEQUENTIAL) {
        msc_path_sequential(G, M, choice);
        return MSC_OK;
    }
    if (composed_pricing && method == MSC_METHOD_DP)
        return msc_path_dp_composed(P, G, M, nthreads, prog, choice, err);
    msc_prices *pm;
    if ((rc = msc_prices_new(P, M, &pm, err)))
        return rc;
    int *start = malloc((size_t)(M - 1) * sizeof *start);
    if (!start) {
        msc_prices_free(pm);
        return msc_fail(err, MSC_ENOMEM, "path: out of memory");
    }
    rc = msc_path_dp(P, G, M, nthreads, prog, pm, start, err);
    if (!rc && method == MSC_METHOD_EXHAUSTIVE)
        rc = msc_path_exhaustive(P, G, M, start, MSC_EXHAUSTIVE_LB_BUDGET,
                                 nthreads, prog, pm, choice, err);
    else if (!rc)
        memcpy(choice, start, (size_t)(M - 1) * sizeof *choice);
    free(start);
    msc_prices_free(pm);
    return rc;
}

int msc_path_solve(msc_method method, const msc_profile *const *P,
                   const msc_pair_graph *G, int M, int nthreads,
                   const msc_progress *prog, msc_result *out, msc_err *err)
{
    memset(out, 0, sizeof *out);
    if (M < 2)
        return msc_fail(err, MSC_EINPUT, "path: %d shapes given; need 2..%d",
                        M, MSC_PATH_MAX_SHAPES);
    int *choice = malloc((size_t)(M - 1) * sizeof *choice);
    if (!choice)
        return msc_fail(err, MSC_ENOMEM, "path: out of memory");
    int rc = msc_path_choose(method, 0, P, G, M, nthreads, prog, choice, err);
    if (!rc)
        rc = msc_result_from_path(P, G, M, choice, out, err);
    free(choice);
    return rc;
}
