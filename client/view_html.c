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

/* up to the title */
static const char page_head[] =
    "<!DOCTYPE html>\n"
    "<!-- written by msc-client view: one self-contained page, nothing is fetched -->\n"
    "<html lang=\"en\">\n"
    "<head>\n"
    "<meta charset=\"utf-8\">\n"
    "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:\">\n"
    "<link rel=\"icon\" href=\"data:,\">\n";

/* the style sheet */
static const char page_css[] =
    "body { margin: 0; font: 13px/1.35 sans-serif; color: #222; background: #f7f7f7; }\n"
    "#hdr { padding: 6px 10px; border-bottom: 1px solid #ccc; background: #fff; }\n"
    "#hdr h1 { font-size: 15px; margin: 0 0 2px 0; }\n"
    "#hdr div { margin: 1px 0; }\n"
    ".bad { color: #c00; }\n"
    "#flips { max-height: 4.1em; overflow-y: auto; }\n"
    ".dim { color: #666; }\n"
    "#grid { position: relative; }\n"
    "#grid canvas { display: block; cursor: crosshair; }\n"
    ".lab { position: absolute; box-sizing: border-box; border: 1px solid #ddd;\n"
    "       pointer-events: none; overflow: hidden; }\n"
    ".lab.sel { border: 2px solid #06c; }\n"
    ".lab.flip { border: 3px solid #d00; }\n"
    ".lab span { display: inline-block; margin: 2px; padding: 1px 4px; font-size: 12px;\n"
    "            background: rgba(255, 255, 255, 0.8); white-space: nowrap; }\n"
    "#views button { font-size: 12px; margin-right: 4px; }\n"
    "#views button.on { font-weight: bold; }\n"
    "#grid.small .lab span { font-size: 10px; margin: 1px; padding: 0 2px; }\n";

/* the header after its first line, and the grid */
static const char page_body[] =
    "<div id=\"params\" class=\"dim\"></div>\n"
    "<div id=\"flips\"></div>\n"
    "<div id=\"views\">View: </div>\n"
    "<div id=\"status\">This page needs JavaScript and WebGL.</div>\n"
    "<div id=\"selftest\" class=\"dim\"></div>\n"
    "</div>\n"
    "<div id=\"grid\"><canvas id=\"gl\"></canvas></div>\n";

/* the viewer; reads window.MSC_DATA */
static const char page_js[] =
    "(function () {\n"
    "\"use strict\";\n"
    "var T0 = performance.now(), D = window.MSC_DATA, ARGS = {};\n"
    "/* the fragment: #selftest, #up=x|y|z, #select=K,V, joined by & */\n"
    "location.hash.slice(1).split(\"&\").forEach(function (kv) {\n"
    "  var i = kv.indexOf(\"=\");\n"
    "  if (kv) ARGS[i < 0 ? kv : kv.slice(0, i)] = i < 0 ? \"\" : kv.slice(i + 1);\n"
    "});\n"
    "var SELFTEST = \"selftest\" in ARGS;\n"
    "var BG = [0.97, 0.97, 0.97];\n"
    "var statusEl = document.getElementById(\"status\");\n"
    "window.onerror = function (msg) {\n"
    "  if (SELFTEST && document.title.indexOf(\"SELFTEST\") !== 0)\n"
    "    document.title = \"SELFTEST FAIL exception: \" + msg;\n"
    "};\n"
    "\n"
    "function say(text, bad) {\n"
    "  statusEl.textContent = text;\n"
    "  statusEl.className = bad ? \"bad\" : \"\";\n"
    "}\n"
    "function stop(why) {\n"
    "  say(why, true);\n"
    "  if (SELFTEST)\n"
    "    document.title = \"SELFTEST FAIL \" + why;\n"
    "  throw new Error(why);\n"
    "}\n"
    "\n"
    "/* An embedded array {t: \"u8\"|\"u16\"|\"u32\", n: count, b: base64 little-endian}\n"
    " * as a typed array of n values, each checked to be below limit (if given). */\n"
    "function arr(a, n, limit) {\n"
    "  if (!a || a.n !== n)\n"
    "    stop(\"embedded data: an array of the wrong length\");\n"
    "  var bin = atob(a.b), w = a.t === \"u8\" ? 1 : a.t === \"u16\" ? 2 : 4;\n"
    "  if (bin.length !== n * w)\n"
    "    stop(\"embedded data: an array of the wrong size\");\n"
    "  var out = w === 1 ? new Uint8Array(n) : w === 2 ? new Uint16Array(n) : new Uint32Array(n);\n"
    "  for (var i = 0, j = 0; i < n; i++, j += w) {\n"
    "    var v = bin.charCodeAt(j);\n"
    "    if (w > 1) v |= bin.charCodeAt(j + 1) << 8;\n"
    "    if (w > 2) v = (v | bin.charCodeAt(j + 2) << 16 | bin.charCodeAt(j + 3) << 24) >>> 0;\n"
    "    if (limit !== undefined && v >= limit)\n"
    "      stop(\"embedded data: an index out of range\");\n"
    "    out[i] = v;\n"
    "  }\n"
    "  return out;\n"
    "}\n"
    "\n"
    "var M = D.shapes.length, NU = D.nu;\n"
    "var shapes = D.shapes.map(function (s) {\n"
    "  var nd = s.shown, q = arr(s.pos, 3 * nd), tri = arr(s.tri, 3 * s.triangles, nd);\n"
    "  var sh = {\n"
    "    name: s.name, nv: s.vertices, nf: s.faces, nd: nd, nt: s.triangles,\n"
    "    rgb: arr(s.rgb, 3 * nd), tri: tri,\n"
    "    orig: s.orig ? arr(s.orig, nd, s.vertices) : null,\n"
    "    cluster: s.cluster ? arr(s.cluster, s.vertices, nd) : null,\n"
    "    to0: arr(s.to0, nd, NU), img: arr(s.img, NU, s.vertices),\n"
    "    p: new Float32Array(3 * nd), n: new Float32Array(3 * nd)\n"
    "  };\n"
    "  if (!sh.orig && nd !== s.vertices)\n"
    "    stop(\"embedded data: shape without its vertex ids\");\n"
    "  var c = [], r = 0, k, i;\n"
    "  for (k = 0; k < 3; k++) {\n"
    "    c[k] = (s.lo[k] + s.hi[k]) / 2;\n"
    "    r += (s.hi[k] - s.lo[k]) * (s.hi[k] - s.lo[k]);\n"
    "  }\n"
    "  for (i = 0; i < 3 * nd; i++) {\n"
    "    k = i % 3;\n"
    "    sh.p[i] = s.lo[k] + (s.hi[k] - s.lo[k]) * q[i] / 65535 - c[k];\n"
    "  }\n"
    "  for (r = 0, i = 0; i < 3 * nd; i += 3) /* fits the cell whatever the rotation */\n"
    "    r = Math.max(r, Math.hypot(sh.p[i], sh.p[i + 1], sh.p[i + 2]));\n"
    "  for (r = r || 1, i = 0; i < 3 * nd; i++)\n"
    "    sh.p[i] /= r;\n"
    "  var P = sh.p, N = sh.n;\n"
    "  for (i = 0; i < tri.length; i += 3) {\n"
    "    var a = 3 * tri[i], b = 3 * tri[i + 1], e = 3 * tri[i + 2];\n"
    "    var ux = P[b] - P[a], uy = P[b + 1] - P[a + 1], uz = P[b + 2] - P[a + 2];\n"
    "    var vx = P[e] - P[a], vy = P[e + 1] - P[a + 1], vz = P[e + 2] - P[a + 2];\n"
    "    var nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;\n"
    "    [a, b, e].forEach(function (o) { N[o] += nx; N[o + 1] += ny; N[o + 2] += nz; });\n"
    "  }\n"
    "  for (i = 0; i < 3 * nd; i += 3) {\n"
    "    var l = Math.hypot(N[i], N[i + 1], N[i + 2]);\n"
    "    if (l > 0) { N[i] /= l; N[i + 1] /= l; N[i + 2] /= l; } else N[i + 2] = 1;\n"
    "  }\n"
    "  return sh;\n"
    "});\n"
    "function origOf(k, d) { return shapes[k].orig ? shapes[k].orig[d] : d; }\n"
    "function shownOf(l, w) { return shapes[l].cluster ? shapes[l].cluster[w] : w; }\n"
    "function pairIndex(a, b) {\n"
    "  if (a > b) { var t = a; a = b; b = t; }\n"
    "  return a * (2 * M - a - 1) / 2 + (b - a - 1);\n"
    "}\n"
    "\n"
    "/* ---- the header ---- */\n"
    "function text(id, s) { document.getElementById(id).textContent = s; }\n"
    "text(\"job\", \"msc view \\u2014 job \" + D.job + (D.name ? \" \\u201c\" + D.name + \"\\u201d\" : \"\") +\n"
    "     \" \\u2014 \" + M + \" shapes\");\n"
    "text(\"params\", \"variant \" + D.params.variant + \", method \" + D.params.method +\n"
    "     \", \" + D.params.extremities + \" extremities, \" + D.params.samples +\n"
    "     \" samples; D = \" + D.distortion.toPrecision(4) + \". Shape 0 is coloured by position, \" +\n"
    "     \"every other shape through its per-vertex map to shape 0.\");\n"
    "var flips = [], flipsOf = shapes.map(function () { return []; });\n"
    "for (var a = 0; a < M; a++)\n"
    "  for (var b = a + 1; b < M; b++) {\n"
    "    var pi = pairIndex(a, b);\n"
    "    if (D.pairs.flip[pi]) {\n"
    "      var po = D.pairs.orientation[pi];\n"
    "      flips.push(a + \"\\u2013\" + b + \" (\" + (po === null ? \"?\" : po.toFixed(3)) + \")\");\n"
    "      flipsOf[a].push(b);\n"
    "      flipsOf[b].push(a);\n"
    "    }\n"
    "  }\n"
    "var fl = document.getElementById(\"flips\");\n"
    "fl.textContent = flips.length ? \"Suspected flips (orientation < 0.5), \" + flips.length +\n"
    "    \" pairs: \" + flips.join(\", \") : \"Suspected flips (orientation < 0.5): none\";\n"
    "fl.className = flips.length ? \"bad\" : \"\";\n"
    "\n"
    "/* ---- WebGL ---- */\n"
    "var canvas = document.getElementById(\"gl\"), grid = document.getElementById(\"grid\");\n"
    "var gl = canvas.getContext(\"webgl\", {antialias: true, preserveDrawingBuffer: true});\n"
    "if (!gl)\n"
    "  stop(\"this browser gives no WebGL context, so the shapes cannot be drawn\");\n"
    "var bigIndex = shapes.some(function (s) { return s.nd > 65535; });\n"
    "if (bigIndex && !gl.getExtension(\"OES_element_index_uint\"))\n"
    "  stop(\"WebGL without 32-bit indices (OES_element_index_uint); use --max-triangles\");\n"
    "\n"
    "function program(vs, fs) {\n"
    "  function sh(type, src) {\n"
    "    var s = gl.createShader(type);\n"
    "    gl.shaderSource(s, src);\n"
    "    gl.compileShader(s);\n"
    "    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS))\n"
    "      stop(\"shader: \" + gl.getShaderInfoLog(s));\n"
    "    return s;\n"
    "  }\n"
    "  var p = gl.createProgram();\n"
    "  gl.attachShader(p, sh(gl.VERTEX_SHADER, vs));\n"
    "  gl.attachShader(p, sh(gl.FRAGMENT_SHADER, fs));\n"
    "  gl.linkProgram(p);\n"
    "  if (!gl.getProgramParameter(p, gl.LINK_STATUS))\n"
    "    stop(\"shader link: \" + gl.getProgramInfoLog(p));\n"
    "  return p;\n"
    "}\n"
    "var meshProg = program(\n"
    "  \"attribute vec3 p; attribute vec3 n; attribute vec3 c;\\n\" +\n"
    "  \"uniform mat3 R; uniform float zoom; varying vec3 vc;\\n\" +\n"
    "  \"void main() {\\n\" +\n"
    "  \"  vec3 q = R * p; vec3 m = R * n;\\n\" +\n"
    "  \"  vc = c * (0.3 + 0.7 * abs(m.z));\\n\" +\n"
    "  \"  gl_Position = vec4(0.9 * zoom * q.xy, -0.5 * q.z, 1.0);\\n\" +\n"
    "  \"}\\n\",\n"
    "  \"precision mediump float; varying vec3 vc;\\n\" +\n"
    "  \"void main() { gl_FragColor = vec4(vc, 1.0); }\\n\");\n"
    "var markProg = program(\n"
    "  \"attribute vec3 p; uniform mat3 R; uniform float zoom; uniform vec3 at; uniform float size;\\n\" +\n"
    "  \"void main() {\\n\" +\n"
    "  \"  vec3 q = R * (at + p);\\n\" +\n"
    "  \"  gl_Position = vec4(0.9 * zoom * q.xy, -0.5 * q.z - 0.03, 1.0); gl_PointSize = size;\\n\" +\n"
    "  \"}\\n\",\n"
    "  /* hollow: a ring, drawn over everything; filled: drawn where visible */\n"
    "  \"precision mediump float; uniform float hollow;\\n\" +\n"
    "  \"void main() {\\n\" +\n"
    "  \"  vec2 d = 2.0 * gl_PointCoord - 1.0; float r = dot(d, d);\\n\" +\n"
    "  \"  if (r > 1.0 || (hollow > 0.5 && r < 0.25)) discard;\\n\" +\n"
    "  \"  gl_FragColor = r < (hollow > 0.5 ? 0.55 : 0.45) ? vec4(1.0, 0.0, 1.0, 1.0) : vec4(0.0, 0.0, 0.0, 1.0);\\n\" +\n"
    "  \"}\\n\");\n"
    "function loc(p, names) {\n"
    "  var o = {};\n"
    "  names.forEach(function (n) {\n"
    "    o[n] = gl.getAttribLocation(p, n);\n"
    "    if (o[n] < 0) o[n] = gl.getUniformLocation(p, n);\n"
    "  });\n"
    "  return o;\n"
    "}\n"
    "var ML = loc(meshProg, [\"p\", \"n\", \"c\", \"R\", \"zoom\"]);\n"
    "var KL = loc(markProg, [\"p\", \"R\", \"zoom\", \"at\", \"size\", \"hollow\"]);\n"
    "function buffer(target, data) {\n"
    "  var b = gl.createBuffer();\n"
    "  gl.bindBuffer(target, b);\n"
    "  gl.bufferData(target, data, gl.STATIC_DRAW);\n"
    "  return b;\n"
    "}\n"
    "shapes.forEach(function (s) {\n"
    "  s.bp = buffer(gl.ARRAY_BUFFER, s.p);\n"
    "  s.bn = buffer(gl.ARRAY_BUFFER, s.n);\n"
    "  s.bc = buffer(gl.ARRAY_BUFFER, s.rgb);\n"
    "  s.bi = buffer(gl.ELEMENT_ARRAY_BUFFER, bigIndex ? new Uint32Array(s.tri) : new Uint16Array(s.tri));\n"
    "});\n"
    "var pointBuf = buffer(gl.ARRAY_BUFFER, new Float32Array([0, 0, 0]));\n"
    "\n"
    "/* ---- camera: one rotation and zoom for every shape ---- */\n"
    "var R, zoom = 1; /* R row-major: view = R model; the view looks along -z */\n"
    "var UP = {x: [0, -1, 0, 1, 0, 0, 0, 0, 1], y: [1, 0, 0, 0, 1, 0, 0, 0, 1],\n"
    "          z: [-1, 0, 0, 0, 0, 1, 0, 1, 0]}; /* that axis up, facing +z, +z, +y */\n"
    "var up = UP[ARGS.up] ? ARGS.up : \"y\";\n"
    "function mul(A, B) {\n"
    "  var C = [];\n"
    "  for (var i = 0; i < 3; i++)\n"
    "    for (var j = 0; j < 3; j++)\n"
    "      C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];\n"
    "  return C;\n"
    "}\n"
    "function orthonormalize(A) {\n"
    "  var x = A.slice(0, 3), y = A.slice(3, 6), l = Math.hypot(x[0], x[1], x[2]), d, k;\n"
    "  for (k = 0; k < 3; k++) x[k] /= l;\n"
    "  d = x[0] * y[0] + x[1] * y[1] + x[2] * y[2];\n"
    "  for (k = 0; k < 3; k++) y[k] -= d * x[k];\n"
    "  l = Math.hypot(y[0], y[1], y[2]);\n"
    "  for (k = 0; k < 3; k++) y[k] /= l;\n"
    "  return x.concat(y, [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]]);\n"
    "}\n"
    "function rotateBy(dx, dy) {\n"
    "  var a = dx * 0.01, b = dy * 0.01, ca = Math.cos(a), sa = Math.sin(a), cb = Math.cos(b), sb = Math.sin(b);\n"
    "  var Ry = [ca, 0, sa, 0, 1, 0, -sa, 0, ca], Rx = [1, 0, 0, 0, cb, -sb, 0, sb, cb];\n"
    "  R = orthonormalize(mul(Rx, mul(Ry, R)));\n"
    "  redraw();\n"
    "}\n"
    "function zoomBy(wheel) {\n"
    "  zoom = Math.min(20, Math.max(0.2, zoom * Math.exp(-wheel * 0.0015)));\n"
    "  redraw();\n"
    "}\n"
    "/* the front view with `axis` up, turned a little to show depth */\n"
    "function resetView(axis) {\n"
    "  up = axis;\n"
    "  zoom = 1;\n"
    "  R = UP[axis];\n"
    "  rotateBy(-35, 18);\n"
    "  document.querySelectorAll(\"#views button\").forEach(function (b) {\n"
    "    b.className = b.textContent === axis + \" up\" ? \"on\" : \"\";\n"
    "  });\n"
    "}\n"
    "function Rgl() { return new Float32Array([R[0], R[3], R[6], R[1], R[4], R[7], R[2], R[5], R[8]]); }\n"
    "\n"
    "/* ---- layout: square cells in a grid, a label over each ---- */\n"
    "var cols = 1, rows = 1, cell = 100, dpr = 1, cellDev = 100, labels = [];\n"
    "shapes.forEach(function (s, k) {\n"
    "  var el = document.createElement(\"div\"), name = document.createElement(\"span\");\n"
    "  var info = document.createElement(\"span\"), flip = document.createElement(\"span\");\n"
    "  el.className = \"lab\";\n"
    "  name.textContent = \"#\" + k + \" \" + s.name;\n"
    "  name.title = s.nv + \" vertices, \" + s.nf + \" faces; shown: \" + s.nd + \" vertices, \" +\n"
    "               s.nt + \" triangles\";\n"
    "  el.appendChild(name);\n"
    "  el.appendChild(document.createElement(\"br\"));\n"
    "  el.appendChild(info);\n"
    "  if (flipsOf[k].length) {\n"
    "    flip.className = \"bad\";\n"
    "    flip.textContent = \"flip? with \" + flipsOf[k].join(\", \");\n"
    "    el.appendChild(document.createElement(\"br\"));\n"
    "    el.appendChild(flip);\n"
    "  }\n"
    "  info.style.display = \"none\";\n"
    "  grid.appendChild(el);\n"
    "  labels.push({el: el, info: info});\n"
    "});\n"
    "function layout() {\n"
    "  var W = Math.max(200, document.documentElement.clientWidth);\n"
    "  var H = Math.max(200, window.innerHeight - document.getElementById(\"hdr\").offsetHeight - 2);\n"
    "  var best = 0, bc = 1;\n"
    "  for (var c = 1; c <= M; c++) {\n"
    "    var s = Math.min(W / c, H / Math.ceil(M / c));\n"
    "    if (s > best) { best = s; bc = c; }\n"
    "  }\n"
    "  if (best < 150) { bc = Math.max(1, Math.floor(W / 150)); best = W / bc; } /* scroll */\n"
    "  cols = bc;\n"
    "  rows = Math.ceil(M / cols);\n"
    "  cell = Math.floor(best);\n"
    "  grid.className = cell < 240 ? \"small\" : \"\";\n"
    "  dpr = window.devicePixelRatio || 1;\n"
    "  cellDev = Math.floor(cell * dpr);\n"
    "  canvas.style.width = cols * cell + \"px\";\n"
    "  canvas.style.height = rows * cell + \"px\";\n"
    "  canvas.width = cols * cellDev;\n"
    "  canvas.height = rows * cellDev;\n"
    "  labels.forEach(function (lb, k) {\n"
    "    var st = lb.el.style;\n"
    "    st.left = (k % cols) * cell + \"px\";\n"
    "    st.top = Math.floor(k / cols) * cell + \"px\";\n"
    "    st.width = st.height = cell + \"px\";\n"
    "  });\n"
    "}\n"
    "\n"
    "/* ---- drawing ---- */\n"
    "var sel = null, pending = false;\n"
    "function draw() {\n"
    "  pending = false;\n"
    "  gl.disable(gl.SCISSOR_TEST);\n"
    "  gl.viewport(0, 0, canvas.width, canvas.height);\n"
    "  gl.clearColor(BG[0], BG[1], BG[2], 1);\n"
    "  gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);\n"
    "  gl.enable(gl.SCISSOR_TEST);\n"
    "  var Rm = Rgl();\n"
    "  shapes.forEach(function (s, k) {\n"
    "    var x = (k % cols) * cellDev, y = canvas.height - (Math.floor(k / cols) + 1) * cellDev;\n"
    "    gl.viewport(x, y, cellDev, cellDev);\n"
    "    gl.scissor(x, y, cellDev, cellDev);\n"
    "    gl.enable(gl.DEPTH_TEST);\n"
    "    gl.useProgram(meshProg);\n"
    "    gl.uniformMatrix3fv(ML.R, false, Rm);\n"
    "    gl.uniform1f(ML.zoom, zoom);\n"
    "    [[s.bp, ML.p, 3, gl.FLOAT, false], [s.bn, ML.n, 3, gl.FLOAT, false],\n"
    "     [s.bc, ML.c, 3, gl.UNSIGNED_BYTE, true]].forEach(function (a) {\n"
    "      gl.bindBuffer(gl.ARRAY_BUFFER, a[0]);\n"
    "      gl.enableVertexAttribArray(a[1]);\n"
    "      gl.vertexAttribPointer(a[1], a[2], a[3], a[4], 0, 0);\n"
    "    });\n"
    "    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, s.bi);\n"
    "    gl.drawElements(gl.TRIANGLES, s.tri.length, bigIndex ? gl.UNSIGNED_INT : gl.UNSIGNED_SHORT, 0);\n"
    "    [ML.p, ML.n, ML.c].forEach(function (a) { gl.disableVertexAttribArray(a); });\n"
    "    if (sel && sel.marks[k] !== undefined) {\n"
    "      var d = sel.marks[k];\n"
    "      gl.useProgram(markProg);\n"
    "      gl.uniformMatrix3fv(KL.R, false, Rm);\n"
    "      gl.uniform1f(KL.zoom, zoom);\n"
    "      gl.uniform3f(KL.at, s.p[3 * d], s.p[3 * d + 1], s.p[3 * d + 2]);\n"
    "      gl.uniform1f(KL.size, (k === sel.k ? 18 : 14) * dpr);\n"
    "      gl.bindBuffer(gl.ARRAY_BUFFER, pointBuf);\n"
    "      gl.enableVertexAttribArray(KL.p);\n"
    "      gl.vertexAttribPointer(KL.p, 3, gl.FLOAT, false, 0, 0);\n"
    "      [0, 1].forEach(function (pass) { /* a ring even when hidden, a disc where seen */\n"
    "        if (pass) gl.enable(gl.DEPTH_TEST); else gl.disable(gl.DEPTH_TEST);\n"
    "        gl.uniform1f(KL.hollow, 1 - pass);\n"
    "        gl.drawArrays(gl.POINTS, 0, 1);\n"
    "      });\n"
    "      gl.disableVertexAttribArray(KL.p);\n"
    "    }\n"
    "  });\n"
    "}\n"
    "function redraw() {\n"
    "  if (!pending) {\n"
    "    pending = true;\n"
    "    requestAnimationFrame(draw);\n"
    "  }\n"
    "}\n"
    "\n"
    "/* ---- picking: a ray through the clicked pixel, the nearest triangle it\n"
    " * hits, the vertex of that triangle nearest the hit ---- */\n"
    "function pick(x, y) { /* CSS pixels from the canvas' top left */\n"
    "  var col = Math.floor(x / cell), row = Math.floor(y / cell), k = row * cols + col;\n"
    "  if (col < 0 || col >= cols || row < 0 || k >= M)\n"
    "    return null;\n"
    "  var vx = ((x - col * cell) / cell * 2 - 1) / (0.9 * zoom);\n"
    "  var vy = (1 - (y - row * cell) / cell * 2) / (0.9 * zoom);\n"
    "  /* view -> model is R transposed; the ray runs along -z of the view */\n"
    "  var o = [R[0] * vx + R[3] * vy + R[6] * 2, R[1] * vx + R[4] * vy + R[7] * 2,\n"
    "           R[2] * vx + R[5] * vy + R[8] * 2];\n"
    "  var dir = [-R[6], -R[7], -R[8]];\n"
    "  var s = shapes[k], P = s.p, T = s.tri, best = Infinity, bt = -1;\n"
    "  for (var i = 0; i < T.length; i += 3) {\n"
    "    var a = 3 * T[i], b = 3 * T[i + 1], c = 3 * T[i + 2];\n"
    "    var e1 = [P[b] - P[a], P[b + 1] - P[a + 1], P[b + 2] - P[a + 2]];\n"
    "    var e2 = [P[c] - P[a], P[c + 1] - P[a + 1], P[c + 2] - P[a + 2]];\n"
    "    var h = [dir[1] * e2[2] - dir[2] * e2[1], dir[2] * e2[0] - dir[0] * e2[2], dir[0] * e2[1] - dir[1] * e2[0]];\n"
    "    var det = e1[0] * h[0] + e1[1] * h[1] + e1[2] * h[2];\n"
    "    if (Math.abs(det) < 1e-12) continue;\n"
    "    var f = 1 / det, sv = [o[0] - P[a], o[1] - P[a + 1], o[2] - P[a + 2]];\n"
    "    var u = f * (sv[0] * h[0] + sv[1] * h[1] + sv[2] * h[2]);\n"
    "    if (u < 0 || u > 1) continue;\n"
    "    var qv = [sv[1] * e1[2] - sv[2] * e1[1], sv[2] * e1[0] - sv[0] * e1[2], sv[0] * e1[1] - sv[1] * e1[0]];\n"
    "    var v = f * (dir[0] * qv[0] + dir[1] * qv[1] + dir[2] * qv[2]);\n"
    "    if (v < 0 || u + v > 1) continue;\n"
    "    var t = f * (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]);\n"
    "    if (t > 0 && t < best) { best = t; bt = i; }\n"
    "  }\n"
    "  if (bt < 0)\n"
    "    return null;\n"
    "  var hit = [o[0] + best * dir[0], o[1] + best * dir[1], o[2] + best * dir[2]], dmin = Infinity, dv = -1;\n"
    "  for (var j = 0; j < 3; j++) {\n"
    "    var w = 3 * T[bt + j];\n"
    "    var dd = Math.hypot(P[w] - hit[0], P[w + 1] - hit[1], P[w + 2] - hit[2]);\n"
    "    if (dd < dmin) { dmin = dd; dv = T[bt + j]; }\n"
    "  }\n"
    "  return {k: k, d: dv};\n"
    "}\n"
    "\n"
    "/* Shown vertex d of shape k: itself on k, and on every other shape l its\n"
    " * image through shape 0 (k -> 0 -> l; exact per-vertex maps when k or l is 0). */\n"
    "function select(k, d) {\n"
    "  var s = shapes[k], i = s.to0[d], marks = [], ids = [];\n"
    "  for (var l = 0; l < M; l++) {\n"
    "    var w = l === k ? origOf(k, d) : shapes[l].img[i];\n"
    "    ids[l] = w;\n"
    "    marks[l] = l === k ? d : shownOf(l, w);\n"
    "  }\n"
    "  sel = {k: k, d: d, v: origOf(k, d), marks: marks, ids: ids};\n"
    "  labels.forEach(function (lb, l) {\n"
    "    var t;\n"
    "    if (l === k) {\n"
    "      t = \"clicked: vertex \" + ids[l];\n"
    "    } else {\n"
    "      var p = pairIndex(k, l), o = D.pairs.orientation[p];\n"
    "      t = \"vertex \" + ids[l] + \" \\u00b7 D \" + D.pairs.distortion[p].toFixed(3) +\n"
    "          \" \\u00b7 orient. \" + (o === null ? \"off\" : o.toFixed(3));\n"
    "    }\n"
    "    lb.info.textContent = t;\n"
    "    lb.info.style.display = \"\";\n"
    "    lb.el.className = \"lab\" + (l === k ? \" sel\" : \"\") +\n"
    "                      (l !== k && D.pairs.flip[pairIndex(k, l)] ? \" flip\" : \"\");\n"
    "  });\n"
    "  say(\"Vertex \" + sel.v + \" of #\" + k + \" \" + s.name + \" and its images on the other \" +\n"
    "      (M - 1) + \" shapes\" + (k === 0 ? \"\" : \" (through shape 0)\") +\n"
    "      \". A red border: that pair is a suspected flip.\");\n"
    "  redraw();\n"
    "}\n"
    "function unselect() {\n"
    "  sel = null;\n"
    "  labels.forEach(function (lb) { lb.info.style.display = \"none\"; lb.el.className = \"lab\"; });\n"
    "  say(defaultStatus);\n"
    "  redraw();\n"
    "}\n"
    "function clickAt(x, y) {\n"
    "  var p = pick(x, y);\n"
    "  if (p)\n"
    "    select(p.k, p.d);\n"
    "  return p;\n"
    "}\n"
    "\n"
    "/* ---- input ---- */\n"
    "var drag = null;\n"
    "function canvasXY(e) {\n"
    "  var r = canvas.getBoundingClientRect();\n"
    "  return [e.clientX - r.left, e.clientY - r.top];\n"
    "}\n"
    "canvas.addEventListener(\"mousedown\", function (e) {\n"
    "  drag = {x: e.clientX, y: e.clientY, moved: 0};\n"
    "  e.preventDefault();\n"
    "});\n"
    "window.addEventListener(\"mousemove\", function (e) {\n"
    "  if (!drag) return;\n"
    "  var dx = e.clientX - drag.x, dy = e.clientY - drag.y;\n"
    "  drag.x = e.clientX;\n"
    "  drag.y = e.clientY;\n"
    "  drag.moved += Math.abs(dx) + Math.abs(dy);\n"
    "  rotateBy(dx, dy);\n"
    "});\n"
    "window.addEventListener(\"mouseup\", function (e) {\n"
    "  if (drag && drag.moved < 4 && e.target === canvas) {\n"
    "    var xy = canvasXY(e);\n"
    "    clickAt(xy[0], xy[1]);\n"
    "  }\n"
    "  drag = null;\n"
    "});\n"
    "canvas.addEventListener(\"wheel\", function (e) {\n"
    "  e.preventDefault();\n"
    "  zoomBy(e.deltaMode === 1 ? e.deltaY * 30 : e.deltaY);\n"
    "}, {passive: false});\n"
    "window.addEventListener(\"keydown\", function (e) {\n"
    "  if (e.key === \"Escape\") unselect();\n"
    "  if (e.key === \"r\") resetView(up);\n"
    "  if (UP[e.key]) resetView(e.key);\n"
    "});\n"
    "window.addEventListener(\"resize\", function () { layout(); draw(); });\n"
    "\n"
    "[\"x\", \"y\", \"z\"].forEach(function (axis) {\n"
    "  var b = document.createElement(\"button\");\n"
    "  b.textContent = axis + \" up\";\n"
    "  b.addEventListener(\"click\", function () { resetView(axis); });\n"
    "  document.getElementById(\"views\").appendChild(b);\n"
    "});\n"
    "var defaultStatus = \"Drag: rotate all shapes \\u00b7 wheel: zoom \\u00b7 click a point: mark it \" +\n"
    "    \"and its images on every other shape (a ring: hidden behind the surface) \\u00b7 \" +\n"
    "    \"Esc: clear \\u00b7 x, y, z: front view with that axis up \\u00b7 r: reset. \" +\n"
    "    \"Hover a name for its vertex counts.\";\n"
    "say(defaultStatus);\n"
    "layout();\n"
    "resetView(up);\n"
    "draw();\n"
    "var loadMs = performance.now() - T0;\n"
    "var m = /^(\\d+),(\\d+)$/.exec(ARGS.select || \"\");\n"
    "if (m && +m[1] < M && +m[2] < shapes[+m[1]].nv)\n"
    "  select(+m[1], shownOf(+m[1], +m[2]));\n"
    "\n"
    "/* ---- #selftest: every shape drawn and coloured, a click on shape 0 marks\n"
    " * every other shape, rotation and zoom change the picture ---- */\n"
    "function pixels() {\n"
    "  draw();\n"
    "  var px = new Uint8Array(canvas.width * canvas.height * 4);\n"
    "  gl.readPixels(0, 0, canvas.width, canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, px);\n"
    "  return px;\n"
    "}\n"
    "function eachPixel(px, k, fn) { /* fn(r, g, b, x, y): device pixels, y from the top */\n"
    "  var x0 = (k % cols) * cellDev, y0 = Math.floor(k / cols) * cellDev, W = canvas.width, H = canvas.height;\n"
    "  for (var y = y0; y < y0 + cellDev; y++)\n"
    "    for (var x = x0; x < x0 + cellDev; x++) {\n"
    "      var o = 4 * ((H - 1 - y) * W + x);\n"
    "      fn(px[o], px[o + 1], px[o + 2], x, y);\n"
    "    }\n"
    "}\n"
    "function selftest() {\n"
    "  var bg = BG.map(function (v) { return Math.round(v * 255); }), problems = [];\n"
    "  var drawn = function (r, g, b) {\n"
    "    return Math.abs(r - bg[0]) + Math.abs(g - bg[1]) + Math.abs(b - bg[2]) > 30;\n"
    "  };\n"
    "  var px = pixels(), coloured = 0, cand = [];\n"
    "  shapes.forEach(function (s, k) {\n"
    "    var n = 0, colours = {};\n"
    "    var cx = (k % cols + 0.5) * cellDev, cy = (Math.floor(k / cols) + 0.5) * cellDev;\n"
    "    eachPixel(px, k, function (r, g, b, x, y) {\n"
    "      if (!drawn(r, g, b)) return;\n"
    "      n++;\n"
    "      colours[(r >> 3) << 10 | (g >> 3) << 5 | (b >> 3)] = 1;\n"
    "      if (k === 0) cand.push([Math.hypot(x - cx, y - cy), x, y]);\n"
    "    });\n"
    "    var nc = Object.keys(colours).length;\n"
    "    if (n >= 50 && nc >= 8) coloured++;\n"
    "    else problems.push(\"shape \" + k + \": \" + n + \" pixels in \" + nc + \" colours\");\n"
    "  });\n"
    "  cand.sort(function (a, b) { return a[0] - b[0]; });\n"
    "  var clicked = null;\n"
    "  for (var i = 0; i < cand.length && i < 200 && !clicked; i++)\n"
    "    clicked = clickAt((cand[i][1] + 0.5) / dpr, (cand[i][2] + 0.5) / dpr);\n"
    "  var marked = 0, ids0 = sel ? sel.ids.slice() : [];\n"
    "  if (!clicked || clicked.k !== 0) {\n"
    "    problems.push(\"a click on a drawn pixel of shape 0 picked no vertex\");\n"
    "  } else {\n"
    "    px = pixels();\n"
    "    shapes.forEach(function (s, k) {\n"
    "      var n = 0;\n"
    "      eachPixel(px, k, function (r, g, b) { if (r > 240 && g < 15 && b > 240) n++; });\n"
    "      if (k !== 0 && n >= 6 && sel.ids[k] < s.nv) marked++;\n"
    "      else if (k !== 0) problems.push(\"shape \" + k + \": \" + n + \" marker pixels\");\n"
    "    });\n"
    "  }\n"
    "  /* a click on the last shape: its images through shape 0 */\n"
    "  var last = M - 1, cl = (last % cols + 0.5) * cellDev, rl = (Math.floor(last / cols) + 0.5) * cellDev;\n"
    "  var candLast = [];\n"
    "  eachPixel(px, last, function (r, g, b, x, y) {\n"
    "    if (drawn(r, g, b) && !(r > 240 && g < 15 && b > 240)) candLast.push([Math.hypot(x - cl, y - rl), x, y]);\n"
    "  });\n"
    "  candLast.sort(function (a, b) { return a[0] - b[0]; });\n"
    "  var clicked2 = null;\n"
    "  for (i = 0; i < candLast.length && i < 200 && !clicked2; i++)\n"
    "    clicked2 = clickAt((candLast[i][1] + 0.5) / dpr, (candLast[i][2] + 0.5) / dpr);\n"
    "  if (!clicked2 || clicked2.k !== last)\n"
    "    problems.push(\"a click on a drawn pixel of shape \" + last + \" picked no vertex\");\n"
    "  var idsLast = sel && clicked2 ? sel.ids.slice() : [];\n"
    "  var R0 = R, z0 = zoom, before = pixels(), changed = 0;\n"
    "  rotateBy(60, 35);\n"
    "  zoomBy(-150);\n"
    "  var after = pixels();\n"
    "  for (i = 0; i < before.length; i += 4)\n"
    "    if (before[i] !== after[i] || before[i + 1] !== after[i + 1] || before[i + 2] !== after[i + 2]) changed++;\n"
    "  if (changed < before.length / 400) problems.push(\"rotate and zoom changed \" + changed + \" pixels\");\n"
    "  R = R0;\n"
    "  zoom = z0;\n"
    "  draw();\n"
    "  var tmax = Math.max.apply(null, shapes.map(function (s) { return s.nt; }));\n"
    "  var result = (problems.length ? \"SELFTEST FAIL \" : \"SELFTEST PASS \") + \"shapes=\" + M +\n"
    "      \" coloured=\" + coloured + \" marked=\" + marked + \" click=0:\" + (ids0.length ? ids0[0] : \"none\") +\n"
    "      \" ids=\" + ids0.join(\",\") + \" click=\" + last + \":\" + (idsLast.length ? idsLast[last] : \"none\") +\n"
    "      \" ids=\" + idsLast.join(\",\") +\n"
    "      \" rotated=\" + changed + \" max_triangles=\" + tmax + \" load_ms=\" + Math.round(loadMs) + (problems.length ? \" problems: \" + problems.join(\"; \") : \"\");\n"
    "  document.title = result;\n"
    "  document.getElementById(\"selftest\").textContent = result;\n"
    "}\n"
    "if (SELFTEST) {\n"
    "  try { selftest(); } catch (e) { document.title = \"SELFTEST FAIL exception: \" + e.message; }\n"
    "}\n"
    "})();\n";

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
    fputs(page_head, f);
    fputs("<title>msc view: job ", f);
    put_html_text(f, r->job_id);
    fprintf(f, " (%zu shapes)</title>\n<style>\n", M);
    fputs(page_css, f);
    fputs("</style>\n</head>\n<body>\n<div id=\"hdr\"><h1 id=\"job\">msc view: job ", f);
    put_html_text(f, r->job_id);
    fprintf(f, ", %zu shapes</h1>\n", M);
    fputs(page_body, f);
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
    fputs(page_js, f);
    fputs("</script>\n</body>\n</html>", f);
    free(uidx);
    free(U);
    free(scratch);
    if (ferror(f))
        return msc_client_fail(err, MSC_CLIENT_EINPUT, "cannot write the HTML page");
    return MSC_CLIENT_OK;
}
