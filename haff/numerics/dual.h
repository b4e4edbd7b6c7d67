/* dual.h: forward-mode derivatives for the closures' Jacobians. A dual number carries a value
 * and its derivative along one direction; each operation applies the chain rule, so a
 * closure writes its equations once and gets their exact derivative with them. */
#ifndef HAFF_DUAL_H
#define HAFF_DUAL_H

#include <math.h>

typedef struct {
    double v, d; /* value, derivative */
} dual;

/* a constant */
static inline dual dc(double v) { return (dual){v, 0}; }
/* a + b, a - b, a b, a s for a constant s, a + c for a constant c, a / b */
static inline dual dadd(dual a, dual b) { return (dual){a.v + b.v, a.d + b.d}; }
static inline dual dsub(dual a, dual b) { return (dual){a.v - b.v, a.d - b.d}; }
static inline dual dmul(dual a, dual b) { return (dual){a.v * b.v, a.d * b.v + a.v * b.d}; }
static inline dual dscale(dual a, double s) { return (dual){a.v * s, a.d * s}; }
static inline dual daddc(dual a, double c) { return (dual){a.v + c, a.d}; }
static inline dual ddiv(dual a, dual b)
{
    double q = a.v / b.v;
    return (dual){q, (a.d - q * b.d) / b.v};
}
/* sqrt a, e^a, ln a */
static inline dual dsqrt(dual a)
{
    double r = sqrt(a.v);
    return (dual){r, 0.5 * a.d / r};
}
static inline dual dexp(dual a)
{
    double e = exp(a.v);
    return (dual){e, e * a.d};
}
static inline dual dlog(dual a) { return (dual){log(a.v), a.d / a.v}; }

#endif
