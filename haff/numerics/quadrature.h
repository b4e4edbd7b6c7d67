/* quadrature.h: integrals on a converged BVP's dense output (bvp_collocation.h), for the
 * closures' y_exp and heights: the 8-point Gauss-Legendre rule and the sum over the mesh
 * intervals. Each closure maps the rule onto an interval in its own variable. */
#ifndef HAFF_QUADRATURE_H
#define HAFF_QUADRATURE_H

#include <stddef.h>

#include "bvp_collocation.h"

/* 8-point Gauss-Legendre on [-1, 1]: the positive nodes (the others are their negatives) and
 * their weights (Abramowitz and Stegun, Table 25.4). */
extern const double haff_gl8_x[4], haff_gl8_w[4];

/* An integral over one mesh interval [a, c] of the dense output of b. */
typedef double (*haff_interval_fn)(const void *par, const haff_bvp *b, double a, double c);
/* The sum of f over the mesh intervals of b, from the first to the last. */
double haff_mesh_integral(const void *par, const haff_bvp *b, haff_interval_fn f);

#endif
