/* Test helper: Kimmel & Sethian's planar-front triangle update, the one
 * fast marching replaced by its circular front (core/profile/geodesic_fmm.c), kept
 * to measure against: geo_fmm_set_update(g, geo_planar_update). */
#ifndef MSC_FMM_PLANAR_H
#define MSC_FMM_PLANAR_H

#include "profile/geodesic_impl.h"

/* T(C) of wedge w from T(X) = tx and T(Y) = ty by a planar front, or
 * +INFINITY when that front does not come from inside the angle XCY. */
double geo_planar_update(const geo_wedge *w, double tx, double ty);

#endif
