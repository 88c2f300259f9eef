/* `msc-client view`: one self-contained HTML page showing every shape of a
 * job side by side in the colours of `fetch --format ply` (shape 0 by
 * position, the others through their per-vertex maps to shape 0), rotated
 * and zoomed together in WebGL; a click on a point marks its images on
 * every other shape, and pairs flagged flip_suspect are listed and
 * outlined. The page fetches nothing: the data and the script (written
 * here, no library) are inline, and its Content-Security-Policy forbids
 * any load.
 *
 * Display: a shape over max_triangles is decimated by vertex clustering on
 * a grid (the finest grid whose clustered mesh keeps at most max_triangles
 * distinct triangles); each cluster is shown at its member nearest the
 * cluster's mean, so every shown vertex is a real vertex of the upload.
 * Embedded per shape: the shown vertices' original ids and every original
 * vertex's cluster (so clicks and marks use real vertex ids), the shown
 * triangles, positions (16 bits per coordinate over the bounding box),
 * colours; for the marks, the vertex of shape 0 each shown vertex maps to
 * (k -> 0), and the image on the shape of each of those vertices of shape
 * 0 (0 -> l), so a click on shape k marks l at the image of k -> 0 -> l.
 * Arrays are base64 of little-endian u8/u16/u32.
 *
 * With the fragment #selftest the page checks itself after drawing (every
 * shape drawn in colour, a click on shape 0 marks every other shape,
 * rotating changes the picture) and writes "SELFTEST PASS ..." or
 * "SELFTEST FAIL ..." into its title; tests/test_view.sh reads it from
 * headless chromium. #select=K,V opens with vertex V of shape K selected,
 * #up=x|y|z with that axis up (default y; buttons and keys switch it);
 * fragments combine with &. */
#include "msc_client.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct view_shape {
    int added;
    uint32_t nv, nd;    /* vertices of the upload, shown vertices */
    size_t nt;          /* shown triangles */
    double lo[3], hi[3];
    uint16_t *pos;      /* nd * 3, quantized over [lo, hi] */
    uint8_t *rgb;       /* nd * 3 */
    uint32_t *tri;      /* nt * 3 shown vertex indices */
    uint32_t *orig;     /* nd original vertex ids; NULL: shown = original */
    uint32_t *cluster;  /* nv: the shown vertex of each original; NULL likewise */
    uint32_t *via0;     /* nd: the vertex of shape 0 each shown vertex maps to */
    uint32_t *from0;    /* V_0: the map 0 -> this shape; NULL for shape 0 */
} view_shape;

struct msc_view {
    const Msc__Result *r;
    uint32_t max_triangles;
    uint8_t *rgb0; /* colours of every vertex of shape 0 */
    view_shape *s;
};

msc_view *msc_view_new(const Msc__Result *r, uint32_t max_triangles)
{
    msc_view *v = calloc(1, sizeof *v);
    if (!v || !(v->s = calloc(r->n_shapes, sizeof *v->s))) {
        free(v);
        return NULL;
    }
    v->r = r;
    v->max_triangles = max_triangles ? max_triangles : MSC_VIEW_MAX_TRIANGLES;
    return v;
}

static void free_shape(view_shape *s)
{
    free(s->pos);
    free(s->rgb);
    free(s->tri);
    free(s->orig);
    free(s->cluster);
    free(s->via0);
    free(s->from0);
}

void msc_view_free(msc_view *v)
{
    if (!v)
        return;
    for (size_t m = 0; m < v->r->n_shapes; m++)
        free_shape(&v->s[m]);
    free(v->s);
    free(v->rgb0);
    free(v);
}

/* ---- decimation by vertex clustering ---- */

typedef struct tri3 {
    uint32_t v[3];
} tri3;

/* Scratch for one shape's clustering: open-addressing hash tables (size a
 * power of two, at least twice the entries) of grid cells and triangles. */
typedef struct grid {
    const double *xyz;
    const uint32_t *tris;
    uint32_t nv;
    size_t nf;
    double lo[3], extent;
    uint64_t *cell_key;  /* ncell slots */
    uint32_t *cell_id;   /* UINT32_MAX: empty */
    size_t ncell;
    uint32_t *tri_slot;  /* ntri slots: index into out + 1, 0 empty */
    size_t ntri;
    uint32_t *cluster;   /* nv */
    tri3 *out;           /* nf */
} grid;

static uint64_t mix(uint64_t x)
{
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdULL;
    x ^= x >> 33;
    x *= 0xc4ceb9fe1a85ec53ULL;
    return x ^ (x >> 33);
}

/* Clusters the vertices on a grid of n cells along the longest side:
 * g->cluster (in order of first vertex), and the distinct non-degenerate
 * triangles in g->out (winding kept, smallest cluster first, in order of
 * first appearance). Returns the number of clusters; *nt gets the
 * triangles'. */
static uint32_t cluster_grid(grid *g, uint32_t n, size_t *nt)
{
    double h = g->extent > 0 ? g->extent / n : 1;
    memset(g->cell_id, 0xff, g->ncell * sizeof *g->cell_id);
    uint32_t nc = 0;
    for (uint32_t v = 0; v < g->nv; v++) {
        uint64_t key = 0;
        for (int k = 0; k < 3; k++) {
            double c = floor((g->xyz[3 * (size_t)v + k] - g->lo[k]) / h);
            uint64_t i = c < 0 ? 0 : c >= n ? n - 1 : (uint64_t)c;
            key = key * ((uint64_t)n + 1) + i;
        }
        size_t at = mix(key) & (g->ncell - 1);
        while (g->cell_id[at] != UINT32_MAX && g->cell_key[at] != key)
            at = (at + 1) & (g->ncell - 1);
        if (g->cell_id[at] == UINT32_MAX) {
            g->cell_key[at] = key;
            g->cell_id[at] = nc++;
        }
        g->cluster[v] = g->cell_id[at];
    }
    memset(g->tri_slot, 0, g->ntri * sizeof *g->tri_slot);
    size_t m = 0;
    for (size_t t = 0; t < g->nf; t++) {
        uint32_t a = g->cluster[g->tris[3 * t]], b = g->cluster[g->tris[3 * t + 1]],
                 c = g->cluster[g->tris[3 * t + 2]];
        if (a == b || b == c || a == c)
            continue;
        tri3 x = a < b && a < c ? (tri3){{a, b, c}} : b < c ? (tri3){{b, c, a}} : (tri3){{c, a, b}};
        size_t at = mix(((uint64_t)x.v[0] << 32 | x.v[1]) ^ mix(x.v[2])) & (g->ntri - 1);
        while (g->tri_slot[at] && memcmp(&g->out[g->tri_slot[at] - 1], &x, sizeof x) != 0)
            at = (at + 1) & (g->ntri - 1);
        if (!g->tri_slot[at]) {
            g->out[m] = x;
            g->tri_slot[at] = (uint32_t)++m;
        }
    }
    *nt = m;
    return nc;
}

static size_t table_size(size_t n)
{
    size_t s = 16;
    while (s < 2 * n)
        s *= 2;
    return s;
}

/* Fills s's shown vertices (orig, cluster), triangles and bounding box from
 * geometry geo, decimated to at most max_triangles. */
static int decimate(view_shape *s, const Msc__GeometryResponse *geo, uint32_t max_triangles,
                    msc_client_err *err)
{
    size_t nf = geo->n_triangles / 3;
    const double *xyz = geo->xyz;
    if (nf <= max_triangles) {
        s->nd = s->nv;
        s->nt = nf;
        s->tri = malloc(nf * 3 * sizeof *s->tri + 1);
        if (!s->tri)
            return msc_client_fail(err, MSC_CLIENT_ENOMEM, "out of memory");
        if (nf)
            memcpy(s->tri, geo->triangles, nf * 3 * sizeof *s->tri);
        return MSC_CLIENT_OK;
    }
    grid g = {.xyz = xyz, .tris = geo->triangles, .nv = s->nv, .nf = nf};
    double hi[3];
    for (int k = 0; k < 3; k++) {
        g.lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
    for (uint32_t v = 0; v < s->nv; v++)
        for (int k = 0; k < 3; k++) {
            g.lo[k] = fmin(g.lo[k], xyz[3 * v + k]);
            hi[k] = fmax(hi[k], xyz[3 * v + k]);
        }
    for (int k = 0; k < 3; k++)
        g.extent = fmax(g.extent, hi[k] - g.lo[k]);
    g.ncell = table_size(s->nv);
    g.ntri = table_size(nf);
    g.cell_key = malloc(g.ncell * sizeof *g.cell_key);
    g.cell_id = malloc(g.ncell * sizeof *g.cell_id);
    g.tri_slot = nf < UINT32_MAX ? malloc(g.ntri * sizeof *g.tri_slot) : NULL;
    g.cluster = malloc((size_t)s->nv * sizeof *g.cluster + 1);
    g.out = malloc(nf * sizeof *g.out);
    double *mean = NULL, *best = NULL;
    int rc = MSC_CLIENT_OK;
    if (!g.cell_key || !g.cell_id || !g.tri_slot || !g.cluster || !g.out) {
        rc = msc_client_fail(err, MSC_CLIENT_ENOMEM, "out of memory");
        goto done;
    }
    /* The finest grid (cells along the longest side, up to 2^20) whose
     * triangles fit, found by doubling then bisection; a grid of one cell
     * has none, so one always does. */
    uint32_t lo = 1, hi_n = 1u << 20, n_ok = 1;
    for (uint32_t n = 8; n <= 1u << 20; n *= 2) {
        size_t nt;
        cluster_grid(&g, n, &nt);
        if (nt > max_triangles) {
            hi_n = n - 1;
            break;
        }
        n_ok = n;
        lo = n + 1;
    }
    while (lo <= hi_n) {
        uint32_t mid = lo + (hi_n - lo) / 2;
        size_t nt;
        cluster_grid(&g, mid, &nt);
        if (nt <= max_triangles) {
            n_ok = mid;
            lo = mid + 1;
        } else {
            hi_n = mid - 1;
        }
    }
    uint32_t nc = cluster_grid(&g, n_ok, &s->nt);
    s->nd = nc;
    s->cluster = g.cluster;
    g.cluster = NULL;
    s->tri = malloc(s->nt * 3 * sizeof *s->tri + 1);
    s->orig = malloc((size_t)nc * sizeof *s->orig + 1);
    mean = calloc((size_t)nc * 4 + 1, sizeof *mean);
    best = malloc((size_t)nc * sizeof *best + 1);
    if (!s->tri || !s->orig || !mean || !best) {
        rc = msc_client_fail(err, MSC_CLIENT_ENOMEM, "out of memory");
        goto done;
    }
    for (size_t t = 0; t < s->nt; t++)
        memcpy(s->tri + 3 * t, g.out[t].v, sizeof g.out[t].v);
    /* each cluster shown at its member nearest the members' mean */
    for (uint32_t v = 0; v < s->nv; v++) {
        double *mc = mean + 4 * (size_t)s->cluster[v];
        for (int k = 0; k < 3; k++)
            mc[k] += xyz[3 * v + k];
        mc[3] += 1;
    }
    for (uint32_t c = 0; c < nc; c++)
        best[c] = INFINITY;
    for (uint32_t v = 0; v < s->nv; v++) {
        uint32_t c = s->cluster[v];
        const double *mc = mean + 4 * (size_t)c;
        double d = 0;
        for (int k = 0; k < 3; k++) {
            double e = xyz[3 * v + k] - mc[k] / mc[3];
            d += e * e;
        }
        if (d < best[c]) {
            best[c] = d;
            s->orig[c] = v;
        }
    }
done:
    free(g.cell_key);
    free(g.cell_id);
    free(g.tri_slot);
    free(g.cluster);
    free(g.out);
    free(mean);
    free(best);
    return rc;
}

static uint32_t orig_of(const view_shape *s, uint32_t d)
{
    return s->orig ? s->orig[d] : d;
}

int msc_view_add_shape(msc_view *v, uint32_t m, const Msc__GeometryResponse *geo,
                       const uint32_t *to0, const uint32_t *from0, msc_client_err *err)
{
    const Msc__Result *r = v->r;
    if (m >= r->n_shapes || v->s[m].added)
        return msc_client_fail(err, MSC_CLIENT_EINPUT, "view: shape %u is not one to add", m);
    if (m > 0 && (!v->s[0].added || !to0 || !from0))
        return msc_client_fail(err, MSC_CLIENT_EINPUT,
                               "view: shape %u needs shape 0 first and both maps", m);
    uint32_t nv = r->shapes[m]->vertices, nv0 = r->shapes[0]->vertices;
    if (geo->n_xyz != (size_t)nv * 3 || geo->n_triangles % 3 != 0)
        return msc_client_fail(err, MSC_CLIENT_EPROTO, "view: the geometry of shape %u does "
                               "not fit its %u vertices", m, nv);
    for (size_t i = 0; i < geo->n_triangles; i++)
        if (geo->triangles[i] >= nv)
            return msc_client_fail(err, MSC_CLIENT_EPROTO,
                                   "view: shape %u has a triangle beyond its vertices", m);
    for (uint32_t u = 0; m > 0 && u < nv; u++)
        if (to0[u] >= nv0)
            return msc_client_fail(err, MSC_CLIENT_EPROTO, "view: map %u->0 out of range", m);
    for (uint32_t u = 0; m > 0 && u < nv0; u++)
        if (from0[u] >= nv)
            return msc_client_fail(err, MSC_CLIENT_EPROTO, "view: map 0->%u out of range", m);

    view_shape *s = &v->s[m];
    s->nv = nv;
    int rc = decimate(s, geo, v->max_triangles, err);
    if (!rc && m == 0) {
        v->rgb0 = malloc((size_t)nv * 3 + 1);
        if (v->rgb0)
            msc_ply_colours(geo, v->rgb0);
    }
    if (!rc) {
        s->pos = malloc((size_t)s->nd * 3 * sizeof *s->pos + 1);
        s->rgb = malloc((size_t)s->nd * 3 + 1);
        s->via0 = malloc((size_t)s->nd * sizeof *s->via0 + 1);
        if (m > 0 && (s->from0 = malloc((size_t)nv0 * sizeof *s->from0)))
            memcpy(s->from0, from0, (size_t)nv0 * sizeof *s->from0);
        if (!v->rgb0 || !s->pos || !s->rgb || !s->via0 || (m > 0 && !s->from0))
            rc = msc_client_fail(err, MSC_CLIENT_ENOMEM, "out of memory");
    }
    if (rc) {
        free_shape(s);
        memset(s, 0, sizeof *s);
        return rc;
    }
    for (int k = 0; k < 3; k++) {
        s->lo[k] = INFINITY;
        s->hi[k] = -INFINITY;
    }
    for (uint32_t d = 0; d < s->nd; d++)
        for (int k = 0; k < 3; k++) {
            double x = geo->xyz[3 * (size_t)orig_of(s, d) + k];
            s->lo[k] = fmin(s->lo[k], x);
            s->hi[k] = fmax(s->hi[k], x);
        }
    for (uint32_t d = 0; d < s->nd; d++) {
        uint32_t o = orig_of(s, d);
        for (int k = 0; k < 3; k++) {
            double span = s->hi[k] - s->lo[k];
            double t = span > 0 ? (geo->xyz[3 * (size_t)o + k] - s->lo[k]) / span : 0;
            s->pos[3 * (size_t)d + k] = (uint16_t)lrint(fmin(fmax(t, 0), 1) * 65535);
        }
        s->via0[d] = m == 0 ? o : to0[o];
        memcpy(s->rgb + 3 * (size_t)d, v->rgb0 + 3 * (size_t)s->via0[d], 3);
    }
    s->added = 1;
    return MSC_CLIENT_OK;
}

void msc_view_shown(const msc_view *v, uint32_t m, uint32_t *vertices, size_t *triangles)
{
    const view_shape *s = m < v->r->n_shapes ? &v->s[m] : NULL;
    *vertices = s ? s->nd : 0;
    *triangles = s ? s->nt : 0;
}

/* ---- writing ---- */

/* Text as a JSON string of plain ASCII: quotes, backslashes, controls and
 * <, >, & escaped (it sits inside a <script>), UTF-8 decoded to \u escapes,
 * invalid bytes as U+FFFD. */
static void put_json_string(FILE *f, const char *text)
{
    const unsigned char *p = (const unsigned char *)(text ? text : "");
    fputc('"', f);
    while (*p) {
        uint32_t c = *p, need = c >= 0xf0 ? 3 : c >= 0xe0 ? 2 : c >= 0xc0 ? 1 : 0;
        size_t len = 1;
        if (c >= 0x80) {
            int ok = c >= 0xc2 && c <= 0xf4;
            c &= 0x3f >> need;
            for (uint32_t i = 1; ok && i <= need; i++) {
                ok = (p[i] & 0xc0) == 0x80;
                c = c << 6 | (p[i] & 0x3f);
            }
            static const uint32_t min[4] = {0, 0x80, 0x800, 0x10000};
            if (!ok || need == 0 || c < min[need] || c > 0x10ffff || (c >= 0xd800 && c <= 0xdfff)) {
                c = 0xfffd;
                len = 1;
            } else {
                len = need + 1;
            }
        }
        p += len;
        if (c >= 0x10000) {
            c -= 0x10000;
            fprintf(f, "\\u%04x\\u%04x", 0xd800 + (c >> 10), 0xdc00 + (c & 0x3ff));
        } else if (c < 0x20 || c >= 0x7f || c == '"' || c == '\\' || c == '<' || c == '>' ||
                   c == '&' || c == '\'') {
            fprintf(f, "\\u%04x", c);
        } else {
            fputc((int)c, f);
        }
    }
    fputc('"', f);
}

/* Text for HTML: printable ASCII, markup characters as entities. */
static void put_html_text(FILE *f, const char *text)
{
    for (const unsigned char *p = (const unsigned char *)text; *p; p++) {
        if (*p == '<')
            fputs("&lt;", f);
        else if (*p == '>')
            fputs("&gt;", f);
        else if (*p == '&')
            fputs("&amp;", f);
        else if (*p == '"')
            fputs("&quot;", f);
        else
            fputc(*p >= 0x20 && *p < 0x7f ? *p : '?', f);
    }
}

typedef struct b64 {
    FILE *f;
    uint8_t in[3];
    int n;
} b64;

static void b64_flush(b64 *b)
{
    static const char abc[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    if (b->n == 0)
        return;
    uint32_t w = (uint32_t)b->in[0] << 16 | (uint32_t)(b->n > 1 ? b->in[1] : 0) << 8 |
                 (b->n > 2 ? b->in[2] : 0);
    char out[4] = {abc[w >> 18], abc[(w >> 12) & 63], b->n > 1 ? abc[(w >> 6) & 63] : '=',
                   b->n > 2 ? abc[w & 63] : '='};
    fwrite(out, 1, 4, b->f);
    b->n = 0;
}

static void b64_put(b64 *b, uint32_t value, int bytes)
{
    for (int i = 0; i < bytes; i++) {
        b->in[b->n++] = (uint8_t)(value >> (8 * i));
        if (b->n == 3)
            b64_flush(b);
    }
}

/* "key":{"t":"u16","n":n,"b":"..."}: n values, in the narrowest of 1, 2
 * or 4 bytes that holds them. get(a, i) reads one. */
typedef uint32_t (*get_fn)(const void *a, size_t i);

static uint32_t get_u8(const void *a, size_t i) { return ((const uint8_t *)a)[i]; }
static uint32_t get_u16(const void *a, size_t i) { return ((const uint16_t *)a)[i]; }
static uint32_t get_u32(const void *a, size_t i) { return ((const uint32_t *)a)[i]; }

static void put_array(FILE *f, const char *key, const void *a, size_t n, get_fn get)
{
    uint32_t max = 0;
    for (size_t i = 0; i < n; i++)
        max = get(a, i) > max ? get(a, i) : max;
    int bytes = max < 256 ? 1 : max < 65536 ? 2 : 4;
    fprintf(f, "\"%s\":{\"t\":\"u%d\",\"n\":%zu,\"b\":\"", key, 8 * bytes, n);
    b64 b = {.f = f};
    for (size_t i = 0; i < n; i++)
        b64_put(&b, get(a, i), bytes);
    b64_flush(&b);
    fputs("\"}", f);
}

/* ---- the page: its fixed parts ---- */

/* The page's fixed parts, built in from client/view/ (embed.sh): up to the
 * title, the style sheet, the header after its first line and the grid,
 * and the viewer, which reads window.MSC_DATA. */
extern const char msc_view_page_head_html[], msc_view_page_css[],
    msc_view_page_body_html[], msc_view_page_js[];

static void write_shape(FILE *f, const msc_view *v, uint32_t m, const uint32_t *uidx,
                       const uint32_t *U, uint32_t nu, uint32_t *scratch)
{
    const view_shape *s = &v->s[m];
    const Msc__Shape *sh = v->r->shapes[m];
    fputs(m ? ",\n{\"name\":" : "\n{\"name\":", f);
    put_json_string(f, sh->name);
    fprintf(f, ",\"vertices\":%u,\"faces\":%u,\"shown\":%u,\"triangles\":%zu,"
               "\"lo\":[%.9g,%.9g,%.9g],\"hi\":[%.9g,%.9g,%.9g],",
            sh->vertices, sh->faces, s->nd, s->nt, s->lo[0], s->lo[1], s->lo[2], s->hi[0],
            s->hi[1], s->hi[2]);
    put_array(f, "pos", s->pos, (size_t)s->nd * 3, get_u16);
    fputc(',', f);
    put_array(f, "rgb", s->rgb, (size_t)s->nd * 3, get_u8);
    fputc(',', f);
    put_array(f, "tri", s->tri, s->nt * 3, get_u32);
    if (s->orig) {
        fputc(',', f);
        put_array(f, "orig", s->orig, s->nd, get_u32);
        fputc(',', f);
        put_array(f, "cluster", s->cluster, s->nv, get_u32);
    }
    /* to0: each shown vertex's image on shape 0, as an index into U */
    for (uint32_t d = 0; d < s->nd; d++)
        scratch[d] = uidx[s->via0[d]];
    fputc(',', f);
    put_array(f, "to0", scratch, s->nd, get_u32);
    /* img: the image on this shape of each vertex of shape 0 in U */
    for (uint32_t i = 0; i < nu; i++)
        scratch[i] = m ? s->from0[U[i]] : U[i];
    fputc(',', f);
    put_array(f, "img", scratch, nu, get_u32);
    fputc('}', f);
}

int msc_view_write_html(FILE *f, const msc_view *v, msc_client_err *err)
{
    const Msc__Result *r = v->r;
    size_t M = r->n_shapes, P = r->n_pairs, most = 0;
    uint32_t nv0 = r->shapes[0]->vertices;
    for (size_t m = 0; m < M; m++) {
        if (!v->s[m].added)
            return msc_client_fail(err, MSC_CLIENT_EINPUT, "view: shape %zu was not added", m);
        most = v->s[m].nd > most ? v->s[m].nd : most;
    }
    if (P != M * (M - 1) / 2)
        return msc_client_fail(err, MSC_CLIENT_EPROTO, "view: %zu pairs for %zu shapes", P, M);
    /* U: the vertices of shape 0 that shown vertices map to, ascending */
    uint32_t *uidx = malloc((size_t)nv0 * sizeof *uidx + 1), *U = NULL, *scratch = NULL, nu = 0;
    if (uidx) {
        memset(uidx, 0, (size_t)nv0 * sizeof *uidx);
        for (size_t m = 0; m < M; m++)
            for (uint32_t d = 0; d < v->s[m].nd; d++)
                uidx[v->s[m].via0[d]] = 1;
        for (uint32_t u = 0; u < nv0; u++)
            nu += uidx[u];
        U = malloc((size_t)nu * sizeof *U + 1);
        scratch = malloc((most > nu ? most : nu) * sizeof *scratch + 1);
    }
    if (!uidx || !U || !scratch) {
        free(uidx);
        free(U);
        return msc_client_fail(err, MSC_CLIENT_ENOMEM, "out of memory");
    }
    for (uint32_t u = 0, i = 0; u < nv0; u++)
        if (uidx[u]) {
            U[i] = u;
            uidx[u] = i++;
        }

    char method[32], variant[32], geodesic[32];
    msc_client_enum_name(&msc__method__descriptor, r->params->method, NULL, method, sizeof method);
    msc_client_enum_name(&msc__variant__descriptor, r->params->variant, NULL, variant, sizeof variant);
    msc_client_enum_name(&msc__geodesic__descriptor, r->params->geodesic, NULL, geodesic,
                         sizeof geodesic);
    fputs(msc_view_page_head_html, f);
    fputs("<title>msc view: job ", f);
    put_html_text(f, r->job_id);
    fprintf(f, " (%zu shapes)</title>\n<style>\n", M);
    fputs(msc_view_page_css, f);
    fputs("</style>\n</head>\n<body>\n<div id=\"hdr\"><h1 id=\"job\">msc view: job ", f);
    put_html_text(f, r->job_id);
    fprintf(f, ", %zu shapes</h1>\n", M);
    fputs(msc_view_page_body_html, f);
    fputs("<script>\nwindow.MSC_DATA = {\"job\":", f);
    put_json_string(f, r->job_id);
    fputs(",\"name\":", f);
    put_json_string(f, r->name);
    fprintf(f, ",\"params\":{\"method\":\"%s\",\"variant\":\"%s\",\"geodesic\":\"%s\","
               "\"extremities\":%u,\"samples\":%u},\"distortion\":%.6g,\"nu\":%u,\n"
               "\"shapes\":[", method, variant, geodesic, r->params->extremities,
            r->params->samples, r->distortion, nu);
    for (uint32_t m = 0; m < M; m++)
        write_shape(f, v, m, uidx, U, nu, scratch);
    fputs("],\n\"pairs\":{\"distortion\":[", f);
    for (size_t p = 0; p < P; p++)
        fprintf(f, "%s%.6g", p ? "," : "", r->pairs[p]->distortion);
    fputs("],\n\"orientation\":[", f);
    for (size_t p = 0; p < P; p++) {
        const Msc__PairMap *pm = r->pairs[p];
        if (pm->has_orientation)
            fprintf(f, "%s%.4f", p ? "," : "", pm->orientation);
        else
            fprintf(f, "%snull", p ? "," : "");
    }
    fputs("],\n\"flip\":[", f);
    for (size_t p = 0; p < P; p++)
        fprintf(f, "%s%d", p ? "," : "",
                r->pairs[p]->has_flip_suspect && r->pairs[p]->flip_suspect ? 1 : 0);
    fputs("]}};\n</script>\n<script>\n", f);
    fputs(msc_view_page_js, f);
    fputs("</script>\n</body>\n</html>", f);
    free(uidx);
    free(U);
    free(scratch);
    if (ferror(f))
        return msc_client_fail(err, MSC_CLIENT_EINPUT, "cannot write the HTML page");
    return MSC_CLIENT_OK;
}
