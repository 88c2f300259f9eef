/* Skeletons of the synthetic creatures: bones carrying tapered capsules whose
 * smooth union is the rest-pose surface, the skinning weights that bind a
 * surface point to the bones, and random joint rotations (poses).
 * Internal to the generator (synth.c); lengths are in metres. */
#ifndef MSC_SYNTH_CREATURE_H
#define MSC_SYNTH_CREATURE_H

#include <stdint.h>

#define SYNTH_MAX_BONES 32
#define SYNTH_MAX_INFLUENCES 4

typedef struct synth_bone {
    int parent;        /* an earlier bone, or -1 for the root */
    double pivot[3];   /* the joint the bone turns about, rest pose */
    double a[3], b[3]; /* capsule axis, rest pose */
    double ra, rb;     /* capsule radius at a and at b */
    double max_angle;  /* radians: poses swing the bone about an axis
                          perpendicular to a->b by an angle in [-max, max];
                          0 keeps it rigid with its parent */
    const char *tip;   /* name of the extremity at the far end of b, or NULL */
} synth_bone;

typedef struct synth_creature {
    int nbones;
    synth_bone bone[SYNTH_MAX_BONES];
    double blend; /* width of the smooth union (log-sum-exp of capsule distances) */
    double skin;  /* width of the joints' blending zones, in limb radii */
    unsigned char touch[SYNTH_MAX_BONES][SYNTH_MAX_BONES]; /* capsules meet */
    int nlimbs;
    int limb[8]; /* each limb's first bone (arms, legs), the rest below it */
} synth_creature;

/* Bone transforms of one pose: a rest point x of bone i goes to R[i] x + t[i]. */
typedef struct synth_pose {
    double R[SYNTH_MAX_BONES][9];
    double t[SYNTH_MAX_BONES][3];
} synth_pose;

/* Skinning weights of one point: n bones (at most SYNTH_MAX_INFLUENCES),
 * weights summing to 1. */
typedef struct synth_weights {
    int n;
    int bone[SYNTH_MAX_INFLUENCES];
    double w[SYNTH_MAX_INFLUENCES];
} synth_weights;

/* Fills c for creature type (an msc_synth_creature) with the fixed pattern
 * of left-right differences scaled by asymmetry (msc_synth_params; 0 gives
 * an exactly mirror-symmetric skeleton), every limb limb_thickness times as
 * thick; returns -1 if the type is unknown. */
int synth_creature_init(int type, double asymmetry, double limb_thickness,
                        synth_creature *c);

/* The implicit function of the rest surface at p: negative inside, about
 * the Euclidean distance near the surface. grad (may be NULL) gets its
 * gradient. */
double synth_implicit(const synth_creature *c, const double p[3], double grad[3]);

/* Moves p onto the rest surface by Newton steps along the gradient. */
void synth_project(const synth_creature *c, double p[3]);

/* Radius of the capsule nearest to p (thickness of the limb there). */
double synth_local_radius(const synth_creature *c, const double p[3]);

/* Smallest capsule radius, and the axis-aligned box holding all capsules. */
double synth_min_radius(const synth_creature *c);
void synth_bounds(const synth_creature *c, double lo[3], double hi[3]);

/* Skinning weights of rest point p: bound rigidly to the bone of the nearest
 * capsule, except within about c->skin limb radii of a joint, where it
 * blends smoothly with the bone on the other side. */
void synth_skin_weights(const synth_creature *c, const double p[3], synth_weights *w);

/* The rest pose (all identities), and a random pose drawn from rng. */
void synth_pose_rest(const synth_creature *c, synth_pose *pose);
void synth_pose_random(const synth_creature *c, uint64_t *rng, synth_pose *pose);

/* Linear blend skinning of rest point p: out = sum_i w_i (R_i p + t_i). */
void synth_skin(const synth_pose *pose, const synth_weights *w, const double p[3],
                double out[3]);

/* Rest position of the extremity of bone i: the apex of its b end cap. */
void synth_tip_point(const synth_creature *c, int i, double p[3]);

#endif
