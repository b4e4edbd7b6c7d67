/* haff_solve.h: steady solves of the vibrated bed for any closure (haff_closure.h), with an
 * error estimate, continuation in the drive x, and sweeps. This is what `haff solve` and
 * `haff sweep` run. The solver names no closure: everything closure-specific is in the table.
 */
#ifndef HAFF_SOLVE_H
#define HAFF_SOLVE_H

#include <stddef.h>

#include "bvp_collocation.h"
#include "haff_closure.h"
#include "haff_model.h"
#include "qi_exact.h"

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

/* The request of a validated scene: closure, bed (haff_model_from_scene), method, points,
 * tolerance (what `haff solve` runs). GV_OK or GV_EINVAL naming the key. */
struct gv_scene;
int haff_request_from_scene(const struct gv_scene *sc, haff_request *rq);

/* closure = auto: the kinetic closure (physical units, nothing fitted), or qi when Haff's
 * constants are calibrated (not all 1) or a method only qi has (exact, paper) is asked for;
 * `haff solve` then falls back to kinetic when qi's validity check fails. The reason for the
 * choice haff_request_from_scene made, in words. */
const char *haff_auto_reason(const haff_request *rq);

/* How the closure's constants stand, for every output: "uncalibrated" (qi, haff at Haff's
 * defaults of 1: T not in physical units), "calibrated" (qi, haff with constants set), or
 * "none" (kinetic: every coefficient follows from the contact parameters). */
const char *haff_constants_label(const haff_request *rq);

/* The area fraction at the wall: the profile's phi (kinetic), or phi_rest rho/rho_rest (qi,
 * haff: their density is in units of the rest pile's, whose area fraction is phi_rest). */
double haff_result_phi_wall(const haff_request *rq, const haff_result *r);

/* Solve. `res` is filled (arrays malloc'd: release with haff_result_free). Returns GV_OK,
 * GV_EINVAL for bad parameters, GV_ECONV only when no solution at all was obtained (a solution
 * that misses the tolerance is returned with converged = 0 and a warning). */
int haff_solve(const haff_request *rq, haff_result *res);
void haff_result_free(haff_result *res);

/* A solver that keeps its workspaces and last solutions between solves: a sequence of
 * solves (a sweep in x) allocates once and starts each solve from the previous one. */
typedef struct haff_solver haff_solver;
haff_solver *haff_solver_new(const haff_request *rq, int *rc);
void haff_solver_free(haff_solver *s);
/* Solve at drive x (the request's other parameters fixed), continuing from the last solve. */
int haff_solver_solve(haff_solver *s, double x, haff_result *res);

/* Allocate the profile arrays of res (n points each, zeroed). */
int haff_result_alloc(haff_result *res, size_t n);
/* Append a formatted warning (at most HAFF_MAX_WARNINGS are kept). */
void haff_result_warn(haff_result *r, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

const char *haff_method_name(haff_method m);

/* The difference of two solutions of closure cl (parameters par) on nested meshes: the max
 * relative difference of T at the nc coarse nodes that the profile reports (the closure's
 * report_top; ln T through its lnT, or Y[0]) against fine node j * stride, and of the two
 * y_exp. Node values Yc, Yf (nvar per node). *lnmax (may be NULL) gets the largest |ln T|
 * compared. The solver's error estimate and the benchmark's error are this one measure. */
double haff_solution_diff(const haff_closure *cl, const void *par, size_t nc, const double *meshc,
                          const double *Yc, double yc, const double *meshf, const double *Yf,
                          size_t stride, double yf, double *lnmax);

/* One BVP solve of the QI problem at `nodes` mesh points with a reusable workspace; fills
 * lnT at the nodes (mesh given back in `mesh`). For the benchmark and the tests. */
int haff_qi_bvp_once(haff_bvp *b, const haff_qi_params *p, double *mesh, double *lnT, long *iters);

/* The request's QI parameters (the fields of the model that the QI closure reads), and a
 * model holding exactly the parameters p (the other fields zero). */
haff_qi_params haff_qi_params_of(const haff_model *m);
haff_model haff_model_of_qi(const haff_qi_params *p);

#endif
