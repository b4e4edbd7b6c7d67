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
#include "haff_result.h"

/* The request of a validated scene: closure, bed (haff_model_from_scene), method, points,
 * tolerance (what `haff solve` runs). GV_OK or GV_EINVAL naming the key. */
struct gv_scene;
int haff_request_from_scene(const struct gv_scene *sc, haff_request *rq);

/* closure = auto: the kinetic closure (physical units, nothing fitted), or qi when Haff's
 * constants are calibrated (not all 1) or a method only qi has (exact, paper) is asked for;
 * `haff solve` then falls back to kinetic when qi's validity check fails. The reason for the
 * choice haff_request_from_scene made, in words. */
const char *haff_auto_reason(const haff_request *rq);

/* What discrete problem the result solves, in words (relax: first-order cells, not the
 * BVP), and where y = 0 and the wall values sit ("the plate's mean position", or sigma/2 above
 * it for the kinetic closure with wall = contact). */
const char *haff_discretisation(const haff_result *r);
const char *haff_wall_plane(const haff_request *rq);

/* Solve rq (made from sc by haff_request_from_scene) as `haff solve` does: with
 * auto_closure, when auto chose qi (calibrated) and its validity check fails, sc's closure is
 * set to the physical one (origin "--closure auto"), rq remade and solved again. reason (n
 * bytes) gets auto's reason in words (untouched without auto_closure). Returns as
 * haff_solve; *res to be freed either way. */
int haff_solve_scene(struct gv_scene *sc, haff_request *rq, int auto_closure, haff_result *res,
                     char *reason, size_t n);

/* How the closure's constants stand, for every output: "uncalibrated" (qi, haff at Haff's
 * defaults of 1: T not in physical units), "calibrated" (qi, haff with constants set), or
 * "none" (kinetic: every coefficient follows from the contact parameters). */
const char *haff_constants_label(const haff_request *rq);


/* Solve. `res` is filled (arrays malloc'd: release with haff_result_free). Returns GV_OK,
 * GV_EINVAL for bad parameters, GV_ECONV only when no solution at all was obtained (a solution
 * that misses the tolerance is returned with converged = 0 and a warning). */
int haff_solve(const haff_request *rq, haff_result *res);

/* A solver that keeps its workspaces and last solutions between solves: a sequence of
 * solves (a sweep in x) allocates once and starts each solve from the previous one. */
typedef struct haff_solver haff_solver;
haff_solver *haff_solver_new(const haff_request *rq, int *rc);
void haff_solver_free(haff_solver *s);
/* Solve at drive x (the request's other parameters fixed), continuing from the last solve. */
int haff_solver_solve(haff_solver *s, double x, haff_result *res);



/* The difference of two solutions of closure cl (parameters par) on nested meshes: the max
 * relative difference of T at the nc coarse nodes that the profile reports (the closure's
 * report_top; ln T through its lnT, or Y[0]) against fine node j * stride, and of the two
 * y_exp. Node values Yc, Yf (nvar per node). *lnmax (may be NULL) gets the largest |ln T|
 * compared. The solver's error estimate and the benchmark's error are this one measure. */
double haff_solution_diff(const haff_closure *cl, const void *par, size_t nc, const double *meshc,
                          const double *Yc, double yc, const double *meshf, const double *Yf,
                          size_t stride, double yf, double *lnmax);


#endif
