/* Test helper: K&S's planar-front update for fast marching (fmm_planar.h). */
#include "fmm_planar.h"

#include <math.h>

/* K&S planar front: gradient g with |g| = 1 and g.(X-C) = tx - T,
 * g.(Y-C) = ty - T. With Q the inverse Gram matrix of CX, CY and
 * s = T - tx, t = (0, ty - tx): (1'Q1) s^2 - 2 (1'Qt) s + t'Qt - 1 = 0; the
 * front comes from inside the angle iff Q (s1 - t) >= 0. */
double geo_planar_update(const geo_wedge *w, double tx, double ty)
{
    double idet = 1.0 / (w->lx * w->lx * w->y1 * w->y1);
    double q11 = (w->y0 * w->y0 + w->y1 * w->y1) * idet; /* |CY|^2 */
    double q12 = -w->lx * w->y0 * idet;
    double q22 = w->lx * w->lx * idet;
    double u = ty - tx;
    double a = q11 + 2.0 * q12 + q22, b = u * (q12 + q22);
    double disc = b * b - a * (q22 * u * u - 1.0);
    if (!(disc >= 0.0))
        return INFINITY;
    double s = (b + sqrt(disc)) / a;
    if (q11 * s + q12 * (s - u) < 0.0 || q12 * s + q22 * (s - u) < 0.0)
        return INFINITY;
    return tx + s;
}
