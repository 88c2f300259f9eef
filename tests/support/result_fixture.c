/* The hand-built result of result_fixture.h. */
#include "result_fixture.h"

#include <string.h>

void result_fixture_init(result_fixture *f)
{
    static const uint32_t ext[3][2] = {{4, 7}, {0, 11}, {3, 2}};
    static const uint32_t samples[3][3] = {{4, 7, 1}, {0, 11, 5}, {3, 2, 6}};
    static const uint32_t vertices[3] = {10, 12, 8}, faces[3] = {16, 20, 12};
    static const uint32_t perm[2][2] = {{1, 0}, {0, 1}};
    static const uint32_t pair_ext[3][2] = {{1, 0}, {1, 0}, {0, 1}};
    static const uint32_t pair_samples[3][3] = {{1, 0, 2}, {2, 0, 1}, {0, 2, 1}};
    static const uint32_t from[3] = {0, 0, 1}, to[3] = {1, 2, 2};
    static const double D[3] = {0.125, 0.1, 1.0 / 3.0};
    static const char *names[3] = {"a.ply", "b.off", "c.obj"};

    memset(f, 0, sizeof *f);
    memcpy(f->ext, ext, sizeof ext);
    memcpy(f->samples, samples, sizeof samples);
    memcpy(f->perm, perm, sizeof perm);
    memcpy(f->pair_ext, pair_ext, sizeof pair_ext);
    memcpy(f->pair_samples, pair_samples, sizeof pair_samples);

    msc__params__init(&f->params);
    f->params.has_extremities = f->params.has_samples = f->params.has_keep = 1;
    f->params.extremities = 2;
    f->params.samples = 3;
    f->params.keep = 4;
    f->params.has_method = f->params.has_geodesic = 1;
    f->params.method = MSC__METHOD__METHOD_SEQUENTIAL;
    f->params.geodesic = MSC__GEODESIC__GEODESIC_DIJKSTRA;

    msc__timing__init(&f->timing);
    f->timing.has_profile_s = f->timing.has_graph_s = f->timing.has_path_s = 1;
    f->timing.profile_s = 1.5;
    f->timing.graph_s = 0.25;
    f->timing.path_s = 0.0625;

    for (int m = 0; m < 3; m++) {
        Msc__Shape *s = &f->shape[m];
        msc__shape__init(s);
        memset(f->sha[m], 0x10 * (m + 1), 32);
        s->has_index = s->has_sha256 = s->has_vertices = s->has_faces = 1;
        s->index = (uint32_t)m;
        s->name = (char *)names[m];
        s->sha256.len = 32;
        s->sha256.data = f->sha[m];
        s->vertices = vertices[m];
        s->faces = faces[m];
        s->n_extremities = 2;
        s->extremities = f->ext[m];
        s->n_samples = 3;
        s->samples = f->samples[m];
        f->shape_ptr[m] = s;
    }
    for (int m = 0; m < 2; m++) {
        msc__permutation__init(&f->path[m]);
        f->path[m].n_perm = 2;
        f->path[m].perm = f->perm[m];
        f->path_ptr[m] = &f->path[m];
    }
    for (int p = 0; p < 3; p++) {
        Msc__PairMap *pm = &f->pair[p];
        msc__pair_map__init(pm);
        pm->has_from = pm->has_to = pm->has_distortion = 1;
        pm->from = from[p];
        pm->to = to[p];
        pm->n_extremities = 2;
        pm->extremities = f->pair_ext[p];
        pm->n_samples = 3;
        pm->samples = f->pair_samples[p];
        pm->distortion = D[p];
        f->pair_ptr[p] = pm;
    }

    Msc__Result *r = &f->r;
    msc__result__init(r);
    r->job_id = (char *)"job-7";
    r->name = (char *)"walk";
    r->params = &f->params;
    r->n_shapes = 3;
    r->shapes = f->shape_ptr;
    r->n_path = 2;
    r->path = f->path_ptr;
    r->n_pairs = 3;
    r->pairs = f->pair_ptr;
    r->has_distortion = r->has_distortion_path = 1;
    r->has_profiles_hit = r->has_profiles_computed = 1;
    r->distortion = 0.25;
    r->distortion_path = 0.2;
    r->timing = &f->timing;
    r->profiles_hit = 1;
    r->profiles_computed = 2;
}

void result_fixture_add_universe(result_fixture *f)
{
    static const uint32_t ue[3][2] = {{0, 1}, {1, 0}, {1, 0}};
    static const uint32_t us[3][3] = {{0, 1, 2}, {1, 0, 2}, {1, 2, 0}};
    memcpy(f->uni_ext, ue, sizeof ue);
    memcpy(f->uni_samples, us, sizeof us);
    for (int m = 0; m < 3; m++) {
        f->shape[m].universe_extremities = f->uni_ext[m];
        f->shape[m].n_universe_extremities = 2;
        f->shape[m].universe_samples = f->uni_samples[m];
        f->shape[m].n_universe_samples = 3;
    }
}
