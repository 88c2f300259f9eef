/* msc-synth: writes a synthetic collection (tools/synth/synth.h) as PLY
 * files, with ground-truth files when the shapes do not share the
 * template's connectivity. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "synth/ply_write.h"
#include "synth/synth.h"

static const char usage_text[] =
    "usage: msc-synth [options] -o DIR\n"
    "\n"
    "Writes a collection of nearly isometric poses of one synthetic creature as\n"
    "DIR/shape_000.ply, DIR/shape_001.ply, ... (DIR is created if missing).\n"
    "Shape 0 is the rest pose; the others bend the joints at random (linear\n"
    "blend skinning, so limbs bend without stretching). Without --retriangulate\n"
    "and --shuffle all shapes have the same vertices and triangles in the same\n"
    "order: the ground truth is the identity and no .gt file is written (stale\n"
    "DIR/shape_K.gt files of the shapes written are removed).\n"
    "\n"
    "options:\n"
    "  --creature NAME     humanoid (5 extremities: head, hands, feet), quadruped\n"
    "                      (6: head, 4 feet, tail) or centaur (8: head, hands,\n"
    "                      4 feet, tail); default humanoid\n"
    "  --shapes M          number of shapes, 1 to 10000; default 6\n"
    "  --vertices V        vertices of the template, 1000 to 100000; default 5000.\n"
    "                      Every shape has exactly V unless retriangulated (then\n"
    "                      within about 12%)\n"
    "  --seed S            random seed, 0 to 2^64-1; default 1. The same options\n"
    "                      give byte-identical files\n"
    "  --asymmetry A       scale of the creature's fixed pattern of small left-right\n"
    "                      differences, 0 to 0.2; default 0.1: one arm (or front\n"
    "                      leg) 10% longer, one leg 10% shorter, the limbs of one\n"
    "                      side thinner or thicker, a shoulder higher, the head\n"
    "                      and tail a little off the axis; a left-right flipped\n"
    "                      map is then measurably less isometric than the true\n"
    "                      one. 0 gives an exactly mirror-symmetric body, on which\n"
    "                      a flipped map is as good as the true one\n"
    "  --limb-thickness T  every arm and leg T times as thick, 0.4 to 1.5; default\n"
    "                      1 (thin limbs test the fold judge; at 0.4 the sample\n"
    "                      orientation check still tells maps from mirrors)\n"
    "  --noise A           move every vertex along its normal by U[-A, A] times\n"
    "                      the shape's mean edge length; default 0\n"
    "  --shot-noise F      move a fraction F (0 to 1) of the vertices in random\n"
    "                      directions by U[0, K] mean edge lengths; default 0\n"
    "  --shot-amplitude K  K for --shot-noise; default 10 (the paper's Sec. 7)\n"
    "  --retriangulate     retriangulate every shape differently and non-uniformly\n"
    "                      (splits, collapses, flips in random regions)\n"
    "  --shuffle           list every shape's vertices in a random order\n"
    "  --ascii             write ascii PLY (default: binary little endian; both\n"
    "                      hold float32 coordinates)\n"
    "  -o, --output DIR    output directory (required)\n"
    "  -h, --help          this text\n"
    "\n"
    "With --retriangulate or --shuffle, DIR/shape_K.gt holds shape K's ground\n"
    "truth against the template: a header line \"msc-gt 1 NV NREF\", then NV lines\n"
    "with to_ref[v] (the template vertex that vertex v of shape K stands for),\n"
    "then NREF lines with from_ref[r] (a vertex of shape K at template vertex r),\n"
    "each a 0-based decimal integer. The true image of vertex v of shape K on\n"
    "shape L is L.from_ref[K.to_ref[v]].\n"
    "\n"
    "Exit status: 0 on success, 1 if generating or writing failed, 2 on a usage\n"
    "error.\n";

static int usage_error(const char *fmt, const char *arg)
{
    fprintf(stderr, "msc-synth: ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\nTry 'msc-synth --help'.\n");
    return 2;
}

static int parse_int(const char *s, long lo, long hi, int *out)
{
    char *end;
    errno = 0;
    long x = strtol(s, &end, 10);
    if (errno || end == s || *end || x < lo || x > hi)
        return -1;
    *out = (int)x;
    return 0;
}

static int parse_double(const char *s, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (errno || end == s || *end || !(x >= lo && x <= hi))
        return -1;
    *out = x;
    return 0;
}

static int parse_u64(const char *s, uint64_t *out)
{
    char *end;
    errno = 0;
    if (*s < '0' || *s > '9')
        return -1;
    unsigned long long x = strtoull(s, &end, 10);
    if (errno || *end)
        return -1;
    *out = (uint64_t)x;
    return 0;
}

/* mkdir -p */
static int make_dirs(const char *path)
{
    char buf[4096];
    size_t n = strlen(path);
    if (n == 0 || n >= sizeof buf)
        return -1;
    memcpy(buf, path, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] != '/' && buf[i] != '\0')
            continue;
        char c = buf[i];
        buf[i] = '\0';
        if (mkdir(buf, 0777) != 0 && errno != EEXIST)
            return -1;
        buf[i] = c;
    }
    struct stat st;
    if (stat(path, &st) != 0)
        return -1;
    if (!S_ISDIR(st.st_mode)) {
        errno = ENOTDIR;
        return -1;
    }
    return 0;
}

static int write_text(const char *path, const char *buf, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    int bad = fwrite(buf, 1, len, f) != len;
    bad |= fclose(f) != 0;
    return bad ? -1 : 0;
}

static int write_collection(const msc_synth_params *p, const msc_synth_collection *c,
                            const char *dir, msc_ply_write_encoding enc)
{
    char path[4200], comment[200];
    for (int k = 0; k < c->n_shapes; k++) {
        const msc_synth_shape *sh = &c->shape[k];
        msc_err err = {0};
        snprintf(comment, sizeof comment, "msc-synth %s seed %llu shape %d of %d",
                 msc_synth_creature_name(p->creature), (unsigned long long)p->seed, k,
                 c->n_shapes);
        snprintf(path, sizeof path, "%s/shape_%03d.ply", dir, k);
        if (msc_ply_write_file(&sh->mesh, enc, comment, path, &err)) {
            fprintf(stderr, "msc-synth: %s\n", err.msg);
            return 1;
        }
        snprintf(path, sizeof path, "%s/shape_%03d.gt", dir, k);
        if (c->same_connectivity) {
            if (unlink(path) != 0 && errno != ENOENT) {
                fprintf(stderr, "msc-synth: %s: cannot remove stale ground truth: %s\n", path,
                        strerror(errno));
                return 1;
            }
            continue;
        }
        char *text;
        size_t len;
        if (msc_synth_gt_format(sh->to_ref, sh->mesh.nv, sh->from_ref, c->nref, &text, &len,
                                &err)) {
            fprintf(stderr, "msc-synth: %s\n", err.msg);
            return 1;
        }
        int rc = write_text(path, text, len);
        free(text);
        if (rc) {
            fprintf(stderr, "msc-synth: %s: cannot write: %s\n", path, strerror(errno));
            return 1;
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    msc_synth_params p;
    msc_synth_params_default(&p);
    const char *dir = NULL;
    msc_ply_write_encoding enc = MSC_PLY_WRITE_BINARY_LE;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            fputs(usage_text, stdout);
            return 0;
        }
        if (strcmp(a, "--retriangulate") == 0) {
            p.retriangulate = 1;
            continue;
        }
        if (strcmp(a, "--shuffle") == 0) {
            p.shuffle = 1;
            continue;
        }
        if (strcmp(a, "--ascii") == 0) {
            enc = MSC_PLY_WRITE_ASCII;
            continue;
        }
        int known = strcmp(a, "--creature") == 0 || strcmp(a, "--shapes") == 0 ||
                    strcmp(a, "--vertices") == 0 || strcmp(a, "--seed") == 0 ||
                    strcmp(a, "--noise") == 0 || strcmp(a, "--shot-noise") == 0 ||
                    strcmp(a, "--shot-amplitude") == 0 || strcmp(a, "--asymmetry") == 0 ||
                    strcmp(a, "--limb-thickness") == 0 ||
                    strcmp(a, "-o") == 0 || strcmp(a, "--output") == 0;
        if (!known)
            return usage_error("unknown option '%s'", a);
        if (i + 1 >= argc)
            return usage_error("option '%s' needs a value", a);
        const char *v = argv[++i];
        int bad = 0;
        if (strcmp(a, "--creature") == 0)
            bad = msc_synth_creature_from_name(v, &p.creature);
        else if (strcmp(a, "--shapes") == 0)
            bad = parse_int(v, 1, MSC_SYNTH_MAX_SHAPES, &p.n_shapes);
        else if (strcmp(a, "--vertices") == 0)
            bad = parse_int(v, MSC_SYNTH_MIN_VERTICES, MSC_SYNTH_MAX_VERTICES, &p.target_vertices);
        else if (strcmp(a, "--seed") == 0)
            bad = parse_u64(v, &p.seed);
        else if (strcmp(a, "--noise") == 0)
            bad = parse_double(v, 0, 100, &p.normal_noise);
        else if (strcmp(a, "--shot-noise") == 0)
            bad = parse_double(v, 0, 1, &p.shot_noise_fraction);
        else if (strcmp(a, "--shot-amplitude") == 0)
            bad = parse_double(v, 0, 1000, &p.shot_noise_amplitude);
        else if (strcmp(a, "--asymmetry") == 0)
            bad = parse_double(v, 0, MSC_SYNTH_MAX_ASYMMETRY, &p.asymmetry);
        else if (strcmp(a, "--limb-thickness") == 0)
            bad = parse_double(v, MSC_SYNTH_MIN_LIMB_THICKNESS, MSC_SYNTH_MAX_LIMB_THICKNESS,
                               &p.limb_thickness);
        else
            dir = v;
        if (bad) {
            fprintf(stderr, "msc-synth: bad value '%s' for %s (see --help for the range)\n", v, a);
            return 2;
        }
    }
    if (!dir)
        return usage_error("%s", "missing -o DIR");
    msc_synth_collection c;
    msc_err err = {0};
    if (msc_synth_generate(&p, &c, &err)) {
        fprintf(stderr, "msc-synth: %s\n", err.msg);
        return 1;
    }
    int rc = 0;
    if (make_dirs(dir)) {
        fprintf(stderr, "msc-synth: %s: cannot create directory: %s\n", dir, strerror(errno));
        rc = 1;
    }
    if (!rc)
        rc = write_collection(&p, &c, dir, enc);
    if (!rc)
        printf("msc-synth: %d %s shapes of %d vertices (template) in %s%s\n", c.n_shapes,
               msc_synth_creature_name(p.creature), c.nref, dir,
               c.same_connectivity ? "" : ", ground truth in shape_K.gt");
    msc_synth_free(&c);
    return rc;
}
