/* A fetched Result as CSV (`msc-client fetch --format csv`), for tools that
 * want rows rather than nested arrays. The format is fixed:
 *
 *   from,to,kind,index,vertex_from,vertex_to
 *   0,1,extremity,0,812,77
 *   ...
 *   0,1,sample,0,812,77
 *   ...
 *
 * First, comment lines starting with '#' give each pair's quality (skip
 * them with e.g. pandas' comment='#'):
 *
 *   # pair from,to,distortion,orientation,flip_suspect
 *   # pair 0,1,0.0412,0.957,0
 *
 * (orientation is empty where the check is off). Then one header line, and
 * one row per pair and correspondence: pairs k < l in
 * the order (0,1), (0,2), ..., (M-2,M-1); within a pair the N extremity
 * rows, then the N-hat sample rows, by index. kind is "extremity" or
 * "sample"; index is i, the extremity or sample index on shape `from`;
 * vertex_from and vertex_to are 0-based vertex ids in the uploaded files of
 * shapes `from` and `to` (the same va, vb as the JSON's pairs). Lines end
 * with \n. Names and timings are in the JSON only. */
#include "msc_client.h"

static int rows(FILE *f, const Msc__PairMap *pm, const char *kind,
                const uint32_t *from_ids, const uint32_t *to_ids,
                const uint32_t *map, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (fprintf(f, "%u,%u,%s,%zu,%u,%u\n", pm->from, pm->to, kind, i,
                    from_ids[i], to_ids[map[i]]) < 0)
            return -1;
    return 0;
}

int msc_result_write_csv(FILE *f, const Msc__Result *r, msc_client_err *err)
{
    int rc = msc_result_check(r, err);
    if (rc)
        return rc;
    int bad = fputs("# pair from,to,distortion,orientation,flip_suspect\n", f) == EOF;
    for (size_t p = 0; !bad && p < r->n_pairs; p++) {
        const Msc__PairMap *pm = r->pairs[p];
        char orient[32] = "";
        if (pm->has_orientation)
            snprintf(orient, sizeof orient, "%.6g", pm->orientation);
        bad = fprintf(f, "# pair %u,%u,%.9g,%s,%d\n", pm->from, pm->to, pm->distortion,
                      orient, pm->has_flip_suspect && pm->flip_suspect) < 0;
    }
    bad = bad || fputs("from,to,kind,index,vertex_from,vertex_to\n", f) == EOF;
    for (size_t p = 0; !bad && p < r->n_pairs; p++) {
        const Msc__PairMap *pm = r->pairs[p];
        const Msc__Shape *a = r->shapes[pm->from], *b = r->shapes[pm->to];
        bad = rows(f, pm, "extremity", a->extremities, b->extremities,
                   pm->extremities, pm->n_extremities) ||
              rows(f, pm, "sample", a->samples, b->samples, pm->samples,
                   pm->n_samples);
    }
    if (bad)
        return msc_client_fail(err, MSC_CLIENT_EINPUT, "cannot write the CSV output");
    return MSC_CLIENT_OK;
}
