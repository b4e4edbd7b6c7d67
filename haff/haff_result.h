/* haff_result.h: what a steady solve is asked (haff_request) and what it gives back
 * (haff_result), for every closure: the solve driver (haff_solve.h) fills it through the
 * closure's table (haff_closure.h), and the commands print and write it. */
#ifndef HAFF_RESULT_H
#define HAFF_RESULT_H

#include <stddef.h>

#include "haff_closure.h"
#include "haff_model.h"

typedef enum { HAFF_EXACT, HAFF_BVP, HAFF_PAPER, HAFF_RELAX } haff_method;

#define HAFF_MAX_WARNINGS 8

typedef struct haff_request {
    const haff_closure *closure; /* NULL: quasi-incompressible */
    haff_model model;            /* the bed (haff_model_from_scene) */
    haff_method method;
    size_t points;     /* profile points (exact, paper) or mesh nodes (bvp); 0 = automatic */
    size_t out_points; /* > 0: sample the profile on this many uniform points in y */
    double tol;        /* relative accuracy in T asked for */
    int stages;        /* Gauss points per interval of the BVP */
    double threshold;  /* s/d above which QI is considered broken */
    int auto_closure;  /* closure = auto: chosen by haff_request_from_scene (haff_auto_reason) */
    int uncalibrated;  /* qi, haff: Haff's constants t = r = gamma = a = 1, the defaults: T is
                          then not in physical units */
} haff_request;

typedef struct haff_result {
    haff_method method;
    size_t n; /* profile points */
    /* profile (n each): height (cm), T (cm^2/s^2, per unit mass), ln T, gap s (cm), density
     * (qi: units of rho_rest; kinetic: the area fraction phi), area fraction phi, pressure p
     * (dyn/cm, per unit width), upward heat flux q (erg/(cm s)) */
    double *y, *lnT, *T, *s, *rho, *phi, *p, *q;
    double T0, s0, rho0;   /* values at the plate (the wall of the theory) */
    double B2;             /* T0 / x^2 */
    double y_exp, y0, l;   /* expansion; qi: y0 = H and l = d sqrt(r/gamma) */
    double s0_over_d;
    double y_fail;         /* lowest height where the closure's validity test fails */
    double error_estimate; /* estimated max relative error of T on the profile */
    int converged;         /* error_estimate <= tol */
    int valid;             /* the closure's own validity test */
    int uncalibrated;      /* qi, haff at Haff's default constants (haff_request.uncalibrated) */
    size_t nodes;          /* BVP mesh nodes (0 for closed forms) */
    long newton_iters;     /* summed over the solves of the error estimate */
    int continuation;      /* continuation steps a cold start needed (0: direct) */
    int relaxed;           /* the BVP started from a time relaxation (relax_mol.h) */
    double t_steady;       /* relax: time (s) at which IDA reached the steady state */
    double ida_vs_kinsol;  /* relax: max |ln T| difference of IDA's and KINSOL's steady states */
    double solve_seconds;  /* wall time of the numerical work (KINSOL, estimate, y_exp) */
    double setup_seconds;  /* wall time of workspace allocation (the first solve of a process
                              also loads the libraries' code: about 1 ms) */
    int nwarn;
    char warnings[HAFF_MAX_WARNINGS][200];
} haff_result;

/* Allocate the profile arrays of res (n points each, zeroed); release with haff_result_free. */
int haff_result_alloc(haff_result *res, size_t n);
/* Append a formatted warning (at most HAFF_MAX_WARNINGS are kept). */
void haff_result_warn(haff_result *r, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
void haff_result_free(haff_result *res);

const char *haff_method_name(haff_method m);

/* The area fraction at the wall: the profile's phi (kinetic), or phi_rest rho/rho_rest (qi,
 * haff: their density is in units of the rest pile's, whose area fraction is phi_rest). */
double haff_result_phi_wall(const haff_request *rq, const haff_result *r);

#endif
