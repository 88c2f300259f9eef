/* Creature skeletons for the synthetic generator: the capsule tables, the
 * implicit rest surface, skinning weights and random poses. */
#include "synth/synth_creature.h"

#include <math.h>
#include <string.h>

#include "synth/synth.h"
#include "synth/synth_rng.h"

#define PI 3.14159265358979323846

typedef struct vec3 {
    double x, y, z;
} vec3;

static vec3 V(double x, double y, double z)
{
    vec3 v = {x, y, z};
    return v;
}

static void put(double d[3], vec3 v)
{
    d[0] = v.x;
    d[1] = v.y;
    d[2] = v.z;
}

/* Appends a bone; pivot == NULL means it turns about a. Returns its index. */
static int add(synth_creature *c, int parent, const vec3 *pivot, vec3 a, vec3 b,
               double ra, double rb, double max_deg, const char *tip)
{
    synth_bone *bn = &c->bone[c->nbones];
    bn->parent = parent;
    put(bn->pivot, pivot ? *pivot : a);
    put(bn->a, a);
    put(bn->b, b);
    bn->ra = ra;
    bn->rb = rb;
    bn->max_angle = max_deg * PI / 180.0;
    bn->tip = tip;
    return c->nbones++;
}

/* Bone j is bone i or hangs from it (parents come before their children). */
static int descends(const synth_creature *c, int j, int i)
{
    while (j > i)
        j = c->bone[j].parent;
    return j == i;
}

static void shift(double x[3], vec3 d)
{
    x[0] += d.x;
    x[1] += d.y;
    x[2] += d.z;
}

/* Moves bone i's far end by d and every bone hanging from i with it: for
 * limb and neck bones, whose children start at their b. */
static void move_end(synth_creature *c, int i, vec3 d)
{
    shift(c->bone[i].b, d);
    for (int j = i + 1; j < c->nbones; j++)
        if (descends(c, j, i)) {
            shift(c->bone[j].a, d);
            shift(c->bone[j].b, d);
            shift(c->bone[j].pivot, d);
        }
}

/* Bone i f times as long, the limb below it following. */
static void stretch(synth_creature *c, int i, double f)
{
    const synth_bone *bn = &c->bone[i];
    move_end(c, i, V((f - 1) * (bn->b[0] - bn->a[0]), (f - 1) * (bn->b[1] - bn->a[1]),
                     (f - 1) * (bn->b[2] - bn->a[2])));
}

/* Bone i and the limb below it f times as thick. */
static void thicken(synth_creature *c, int i, double f)
{
    for (int j = i; j < c->nbones; j++)
        if (descends(c, j, i)) {
            c->bone[j].ra *= f;
            c->bone[j].rb *= f;
        }
}

/* Bones from `first` to the extremity (each the next one's parent) f times
 * as long. */
static void stretch_limb(synth_creature *c, int first, double f)
{
    for (int j = first; j < c->nbones; j++)
        if (j == first || c->bone[j].parent == j - 1)
            stretch(c, j, f);
        else
            return;
}

/* Asymmetry of a human upper body (humanoid and centaur), a fixed pattern
 * scaled by a (msc_synth_params.asymmetry): the right arm (1 + a) times as
 * long, the left one (1 - a/2) times as thick, the left shoulder 0.25 a m
 * higher, the head 0.25 a m off the axis towards the left. Bones are
 * indexed [right, left]; left is the unit lateral vector pointing to the
 * body's left. */
static void asymmetric_arms(synth_creature *c, double a, vec3 left, int neck, const int sh[2],
                            const int up[2])
{
    stretch_limb(c, up[0], 1 + a);
    thicken(c, up[1], 1 - a / 2);
    move_end(c, sh[1], V(0, 0, 0.25 * a));
    move_end(c, neck, V(0.25 * a * left.x, 0.25 * a * left.y, 0));
}

/* z up, y forward, x lateral (+x is the right side: facing +y). Twin capsules with a
 * zero swing widen the pelvis and chest; the A-pose keeps the arms clear of
 * the torso so the union has no handle. */
static void humanoid(synth_creature *c, double asym)
{
    vec3 spine_pivot = V(0, 0, 1.05), neck_pivot = V(0, 0, 1.42), head_pivot = V(0, 0, 1.55);
    int pelvis = add(c, -1, NULL, V(0.05, 0, 0.92), V(0.05, 0, 1.08), 0.11, 0.11, 0, NULL);
    add(c, pelvis, NULL, V(-0.05, 0, 0.92), V(-0.05, 0, 1.08), 0.11, 0.11, 0, NULL);
    int spine = add(c, pelvis, &spine_pivot, V(0.06, 0, 1.10), V(0.07, 0, 1.36), 0.11, 0.12, 20, NULL);
    add(c, spine, NULL, V(-0.06, 0, 1.10), V(-0.07, 0, 1.36), 0.11, 0.12, 0, NULL);
    int neck = add(c, spine, &neck_pivot, V(0, 0, 1.40), V(0, 0, 1.55), 0.05, 0.048, 30, NULL);
    add(c, neck, &head_pivot, V(0, 0.01, 1.62), V(0, 0.01, 1.68), 0.095, 0.09, 25, "head");
    int sh[2], up[2], th[2];
    for (int side = 0; side < 2; side++) {
        double s = side == 0 ? 1 : -1;
        sh[side] = add(c, spine, NULL, V(s * 0.06, 0, 1.36), V(s * 0.20, 0, 1.38), 0.06, 0.055, 0, NULL);
        up[side] = add(c, sh[side], NULL, V(s * 0.20, 0, 1.38), V(s * 0.32, 0, 1.12), 0.048, 0.04, 60, NULL);
        c->limb[c->nlimbs++] = up[side];
        int fo = add(c, up[side], NULL, V(s * 0.32, 0, 1.12), V(s * 0.42, 0, 0.88), 0.038, 0.03, 60, NULL);
        vec3 wrist = V(s * 0.42, 0, 0.88);
        add(c, fo, &wrist, V(s * 0.425, 0, 0.86), V(s * 0.45, 0, 0.76), 0.03, 0.022, 30,
            side == 0 ? "hand_r" : "hand_l");
        th[side] = add(c, pelvis, NULL, V(s * 0.09, 0, 0.92), V(s * 0.11, 0, 0.50), 0.085, 0.055, 45, NULL);
        c->limb[c->nlimbs++] = th[side];
        int sn = add(c, th[side], NULL, V(s * 0.11, 0, 0.50), V(s * 0.12, 0, 0.09), 0.052, 0.035, 60, NULL);
        vec3 ankle = V(s * 0.12, 0, 0.09);
        add(c, sn, &ankle, V(s * 0.12, -0.03, 0.05), V(s * 0.13, 0.15, 0.035), 0.04, 0.03, 25,
            side == 0 ? "foot_r" : "foot_l");
    }
    /* The left leg (1 - a) times as long (its foot lifts), (1 + a/2) as thick. */
    asymmetric_arms(c, asym, V(-1, 0, 0), neck, sh, up);
    stretch_limb(c, th[1], 1 - asym);
    thicken(c, th[1], 1 + asym / 2);
}

/* The horse-like body, four legs and tail shared by quadruped and centaur:
 * z up, x forward, y lateral (+y is the left side). Asymmetry a: the front
 * right leg (1 + a) times as long, the hind left leg (1 - a), the front left
 * leg (1 - a/2) times as thick, the tail's root 0.25 a m off the axis
 * towards the right and the tail curling 0.5 a m further at each of its two
 * joints. Returns the chest (root) bone. */
static int horse_body(synth_creature *c, double chest_end, double asym)
{
    vec3 waist = V(0.05, 0, 0.75);
    int chest = add(c, -1, NULL, V(0.05, 0, 0.75), V(chest_end, 0, 0.78), 0.15, 0.15, 0, NULL);
    int rear = add(c, chest, &waist, V(0.05, 0, 0.75), V(-0.40, 0, 0.76), 0.15, 0.14, 15, NULL);
    vec3 root = V(-0.48, -0.25 * asym, 0.82), knot = V(-0.68, -0.75 * asym, 0.74);
    int t1 = add(c, rear, NULL, root, knot, 0.035, 0.028, 45, NULL);
    add(c, t1, NULL, knot, V(-0.90, -1.25 * asym, 0.62), 0.028, 0.018, 45, "tail");
    static const char *const names[4] = {"foot_fl", "foot_fr", "foot_hl", "foot_hr"};
    int up[4];
    for (int leg = 0; leg < 4; leg++) {
        double x = leg < 2 ? 0.25 : -0.30, s = leg % 2 == 0 ? 1 : -1;
        up[leg] = add(c, leg < 2 ? chest : rear, NULL, V(x, s * 0.09, 0.70), V(x, s * 0.10, 0.38),
                      0.065, 0.045, 40, NULL);
        c->limb[c->nlimbs++] = up[leg];
        int lo = add(c, up[leg], NULL, V(x, s * 0.10, 0.38), V(x, s * 0.10, 0.07), 0.042, 0.03, 50, NULL);
        vec3 ankle = V(x, s * 0.10, 0.07);
        add(c, lo, &ankle, V(x, s * 0.10, 0.045), V(x + 0.07, s * 0.10, 0.035), 0.035, 0.028, 20,
            names[leg]);
    }
    stretch_limb(c, up[1], 1 + asym);
    stretch_limb(c, up[2], 1 - asym);
    thicken(c, up[0], 1 - asym / 2);
    return chest;
}

/* Asymmetry a: besides the body's, the head 0.25 a m off the axis towards
 * the left. */
static void quadruped(synth_creature *c, double asym)
{
    int chest = horse_body(c, 0.35, asym);
    vec3 neck_pivot = V(0.38, 0, 0.80), head_pivot = V(0.55, 0, 1.02);
    int neck = add(c, chest, &neck_pivot, V(0.38, 0, 0.82), V(0.55, 0, 1.02), 0.075, 0.06, 40, NULL);
    add(c, neck, &head_pivot, V(0.56, 0, 1.04), V(0.76, 0, 0.98), 0.075, 0.045, 30, "head");
    move_end(c, neck, V(0, 0.25 * asym, 0));
}

static void centaur(synth_creature *c, double asym)
{
    int chest = horse_body(c, 0.30, asym);
    vec3 waist = V(0.34, 0, 0.88), neck_pivot = V(0.37, 0, 1.25), head_pivot = V(0.37, 0, 1.38);
    int torso = add(c, chest, &waist, V(0.36, 0.05, 0.92), V(0.37, 0.06, 1.18), 0.10, 0.115, 20, NULL);
    add(c, torso, NULL, V(0.36, -0.05, 0.92), V(0.37, -0.06, 1.18), 0.10, 0.115, 0, NULL);
    int neck = add(c, torso, &neck_pivot, V(0.37, 0, 1.24), V(0.37, 0, 1.38), 0.045, 0.045, 30, NULL);
    add(c, neck, &head_pivot, V(0.38, 0, 1.45), V(0.38, 0, 1.51), 0.085, 0.08, 25, "head");
    /* Built left (+y) first; indexed [right, left]. */
    int sh[2], up[2];
    for (int side = 0; side < 2; side++) {
        double s = side == 0 ? 1 : -1;
        int i = 1 - side;
        sh[i] = add(c, torso, NULL, V(0.37, s * 0.06, 1.18), V(0.37, s * 0.19, 1.20), 0.055, 0.05, 0, NULL);
        up[i] = add(c, sh[i], NULL, V(0.37, s * 0.19, 1.20), V(0.40, s * 0.30, 0.96), 0.045, 0.038, 60, NULL);
        c->limb[c->nlimbs++] = up[i];
        int fo = add(c, up[i], NULL, V(0.40, s * 0.30, 0.96), V(0.46, s * 0.38, 0.74), 0.036, 0.028, 60, NULL);
        vec3 wrist = V(0.46, s * 0.38, 0.74);
        add(c, fo, &wrist, V(0.465, s * 0.385, 0.72), V(0.48, s * 0.40, 0.62), 0.028, 0.02, 30,
            side == 0 ? "hand_l" : "hand_r");
    }
    asymmetric_arms(c, asym, V(0, 1, 0), neck, sh, up);
}

static double capsule(const synth_bone *bn, const double p[3], double q[3], double *r,
                      double dr[3]);

/* Capsules i and j overlap or nearly touch in the rest pose (sampled
 * along i's axis). */
static int touching(const synth_creature *c, int i, int j)
{
    const synth_bone *bi = &c->bone[i];
    for (int s = 0; s <= 32; s++) {
        double t = s / 32.0, p[3], q[3], r;
        for (int k = 0; k < 3; k++)
            p[k] = bi->a[k] + t * (bi->b[k] - bi->a[k]);
        if (capsule(&c->bone[j], p, q, &r, NULL) < bi->ra + t * (bi->rb - bi->ra) + 0.02)
            return 1;
    }
    return 0;
}

int synth_creature_init(int type, double asymmetry, double limb_thickness,
                        synth_creature *c)
{
    memset(c, 0, sizeof *c);
    c->blend = 0.012;
    c->skin = 1.0;
    switch (type) {
    case MSC_SYNTH_HUMANOID: humanoid(c, asymmetry); break;
    case MSC_SYNTH_QUADRUPED: quadruped(c, asymmetry); break;
    case MSC_SYNTH_CENTAUR: centaur(c, asymmetry); break;
    default: return -1;
    }
    for (int i = 0; i < c->nlimbs; i++)
        thicken(c, c->limb[i], limb_thickness);
    for (int i = 0; i < c->nbones; i++)
        for (int j = 0; j < c->nbones; j++)
            c->touch[i][j] = i == j || touching(c, i, j) || touching(c, j, i);
    return 0;
}

/* Signed distance-like value of p to bone i's tapered capsule (exact for
 * an untapered one); q gets the nearest axis point, *r the radius there and
 * dr (may be NULL) the gradient of that radius with respect to p. */
static double capsule(const synth_bone *bn, const double p[3], double q[3], double *r,
                      double dr[3])
{
    double ab[3], ap[3], l2 = 0, t = 0;
    for (int k = 0; k < 3; k++) {
        ab[k] = bn->b[k] - bn->a[k];
        ap[k] = p[k] - bn->a[k];
        l2 += ab[k] * ab[k];
        t += ab[k] * ap[k];
    }
    t = l2 > 0 ? t / l2 : 0;
    int inside = t > 0 && t < 1;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    double d2 = 0;
    for (int k = 0; k < 3; k++) {
        q[k] = bn->a[k] + t * ab[k];
        d2 += (p[k] - q[k]) * (p[k] - q[k]);
        if (dr)
            dr[k] = inside ? (bn->rb - bn->ra) * ab[k] / l2 : 0;
    }
    *r = bn->ra + t * (bn->rb - bn->ra);
    return sqrt(d2) - *r;
}

/* Beyond this many widths a capsule's share of a softmax is below 1e-13. */
#define SOFTMAX_CUTOFF 30.0

double synth_implicit(const synth_creature *c, const double p[3], double grad[3])
{
    double d[SYNTH_MAX_BONES], q[SYNTH_MAX_BONES][3], dr[SYNTH_MAX_BONES][3], r, m = INFINITY;
    for (int i = 0; i < c->nbones; i++) {
        d[i] = capsule(&c->bone[i], p, q[i], &r, grad ? dr[i] : NULL);
        if (d[i] < m)
            m = d[i];
    }
    double sum = 0, g[3] = {0, 0, 0};
    for (int i = 0; i < c->nbones; i++) {
        double x = (d[i] - m) / c->blend;
        if (x > SOFTMAX_CUTOFF)
            continue;
        double e = exp(-x);
        sum += e;
        if (!grad)
            continue;
        double len = 0;
        for (int k = 0; k < 3; k++)
            len += (p[k] - q[i][k]) * (p[k] - q[i][k]);
        len = sqrt(len);
        for (int k = 0; k < 3; k++)
            g[k] += e * ((len > 0 ? (p[k] - q[i][k]) / len : 0) - dr[i][k]);
    }
    if (grad)
        for (int k = 0; k < 3; k++)
            grad[k] = g[k] / sum;
    return m - c->blend * log(sum);
}

/* To within a micrometre, far below any edge length here. */
void synth_project(const synth_creature *c, double p[3])
{
    for (int it = 0; it < 8; it++) {
        double g[3], f = synth_implicit(c, p, g);
        double g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        if (fabs(f) < 1e-6 || g2 < 1e-12)
            return;
        for (int k = 0; k < 3; k++)
            p[k] -= f * g[k] / g2;
    }
}

double synth_local_radius(const synth_creature *c, const double p[3])
{
    double best = INFINITY, rbest = 0, q[3], r;
    for (int i = 0; i < c->nbones; i++) {
        double d = capsule(&c->bone[i], p, q, &r, NULL);
        if (d < best) {
            best = d;
            rbest = r;
        }
    }
    return rbest;
}

double synth_min_radius(const synth_creature *c)
{
    double r = INFINITY;
    for (int i = 0; i < c->nbones; i++) {
        r = fmin(r, c->bone[i].ra);
        r = fmin(r, c->bone[i].rb);
    }
    return r;
}

void synth_bounds(const synth_creature *c, double lo[3], double hi[3])
{
    for (int k = 0; k < 3; k++) {
        lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
    for (int i = 0; i < c->nbones; i++) {
        const synth_bone *bn = &c->bone[i];
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], fmin(bn->a[k] - bn->ra, bn->b[k] - bn->rb));
            hi[k] = fmax(hi[k], fmax(bn->a[k] + bn->ra, bn->b[k] + bn->rb));
        }
    }
}

void synth_skin_weights(const synth_creature *c, const double p[3], synth_weights *w)
{
    double d[SYNTH_MAX_BONES], r[SYNTH_MAX_BONES], q[3];
    int owner = 0;
    for (int i = 0; i < c->nbones; i++) {
        d[i] = capsule(&c->bone[i], p, q, &r[i], NULL);
        if (d[i] < d[owner])
            owner = i;
    }
    /* Weight of a bone: smoothstep of how much farther its capsule is than
     * the nearest one, over a zone of c->skin limb radii. Only capsules that
     * touch the nearest one count, so a hand never follows a thigh it
     * happens to be near. */
    double e[SYNTH_MAX_BONES];
    for (int i = 0; i < c->nbones; i++) {
        double x = 1 - (d[i] - d[owner]) / (c->skin * 0.5 * (r[i] + r[owner]));
        e[i] = c->touch[owner][i] && x > 0 ? x * x * (3 - 2 * x) : 0;
    }
    /* The strongest few, ties to the lower bone index, renormalized. */
    w->n = 0;
    while (w->n < SYNTH_MAX_INFLUENCES) {
        int best = -1;
        for (int i = 0; i < c->nbones; i++)
            if (e[i] > 0 && (best < 0 || e[i] > e[best]))
                best = i;
        if (best < 0)
            break;
        w->bone[w->n] = best;
        w->w[w->n++] = e[best];
        e[best] = 0;
    }
    double sum = 0;
    for (int j = 0; j < w->n; j++)
        sum += w->w[j];
    for (int j = 0; j < w->n; j++)
        w->w[j] /= sum;
}

static void identity(double R[9])
{
    for (int k = 0; k < 9; k++)
        R[k] = k % 4 == 0 ? 1 : 0;
}

/* Rotation by angle about the unit axis u (Rodrigues). */
static void rotation(const double u[3], double angle, double R[9])
{
    double cs = cos(angle), sn = sin(angle), v = 1 - cs;
    R[0] = cs + u[0] * u[0] * v;
    R[1] = u[0] * u[1] * v - u[2] * sn;
    R[2] = u[0] * u[2] * v + u[1] * sn;
    R[3] = u[1] * u[0] * v + u[2] * sn;
    R[4] = cs + u[1] * u[1] * v;
    R[5] = u[1] * u[2] * v - u[0] * sn;
    R[6] = u[2] * u[0] * v - u[1] * sn;
    R[7] = u[2] * u[1] * v + u[0] * sn;
    R[8] = cs + u[2] * u[2] * v;
}

static void matvec(const double R[9], const double x[3], double y[3])
{
    for (int i = 0; i < 3; i++)
        y[i] = R[3 * i] * x[0] + R[3 * i + 1] * x[1] + R[3 * i + 2] * x[2];
}

static void matmul(const double A[9], const double B[9], double C[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

void synth_pose_rest(const synth_creature *c, synth_pose *pose)
{
    for (int i = 0; i < c->nbones; i++) {
        identity(pose->R[i]);
        pose->t[i][0] = pose->t[i][1] = pose->t[i][2] = 0;
    }
}

/* Unit vector from a to b. */
static void direction(const synth_bone *bn, double d[3])
{
    double n = 0;
    for (int k = 0; k < 3; k++) {
        d[k] = bn->b[k] - bn->a[k];
        n += d[k] * d[k];
    }
    n = sqrt(n);
    for (int k = 0; k < 3; k++)
        d[k] /= n;
}

/* A random unit vector perpendicular to the bone, so that the joint swings
 * rather than twists (twisting is what collapses linear blend skinning). */
static void swing_axis(const synth_bone *bn, uint64_t *rng, double u[3])
{
    double d[3];
    direction(bn, d);
    for (;;) {
        double x[3], dot = 0, len = 0;
        for (int k = 0; k < 3; k++) {
            x[k] = synth_rng_range(rng, -1, 1);
            dot += x[k] * d[k];
        }
        for (int k = 0; k < 3; k++) {
            x[k] -= dot * d[k];
            len += x[k] * x[k];
        }
        if (len > 0.01) {
            len = sqrt(len);
            for (int k = 0; k < 3; k++)
                u[k] = x[k] / len;
            return;
        }
    }
}

void synth_pose_random(const synth_creature *c, uint64_t *rng, synth_pose *pose)
{
    for (int i = 0; i < c->nbones; i++) {
        const synth_bone *bn = &c->bone[i];
        double L[9], Rp[9], tp[3] = {0, 0, 0};
        identity(L);
        if (bn->max_angle > 0) {
            double u[3];
            swing_axis(bn, rng, u);
            rotation(u, synth_rng_range(rng, -bn->max_angle, bn->max_angle), L);
        }
        if (bn->parent >= 0) {
            memcpy(Rp, pose->R[bn->parent], sizeof Rp);
            memcpy(tp, pose->t[bn->parent], sizeof tp);
        } else {
            identity(Rp);
        }
        /* G(x) = Gp(L (x - pivot) + pivot) */
        double Lc[3], off[3], Rpo[3];
        matvec(L, bn->pivot, Lc);
        for (int k = 0; k < 3; k++)
            off[k] = bn->pivot[k] - Lc[k];
        matmul(Rp, L, pose->R[i]);
        matvec(Rp, off, Rpo);
        for (int k = 0; k < 3; k++)
            pose->t[i][k] = Rpo[k] + tp[k];
    }
}

void synth_skin(const synth_pose *pose, const synth_weights *w, const double p[3],
                double out[3])
{
    out[0] = out[1] = out[2] = 0;
    for (int j = 0; j < w->n; j++) {
        double y[3];
        int i = w->bone[j];
        matvec(pose->R[i], p, y);
        for (int k = 0; k < 3; k++)
            out[k] += w->w[j] * (y[k] + pose->t[i][k]);
    }
}

void synth_tip_point(const synth_creature *c, int i, double p[3])
{
    const synth_bone *bn = &c->bone[i];
    double d[3];
    direction(bn, d);
    for (int k = 0; k < 3; k++)
        p[k] = bn->b[k] + bn->rb * d[k];
}
