/* haff_closure.h: what a closure of the steady vibrated-bed problem provides, and the
 * registry that lists them.
 *
 * A closure is one const table in its own file of closures/. The solver (haff_solve.c) and the
 * command line see only the table: the closure owns its parameters (derived from haff_model),
 * its unknowns and their first-order system for the collocation BVP (bvp_collocation.h), the
 * mesh, the residual tolerance, the initial guess, the expansion, the derived output fields,
 * the validity check, and how its results are named and shown (the output descriptor).
 *
 * The closures are those of the registry (haff_registry.c): qi (Haff's equations in the
 * quasi-incompressible limit, paper Sec. 3; closure_qi.c, qi_exact.h), kinetic (revised
 * Enskog theory of inelastic disks on the mass coordinate; closure_kinetic.c) and haff (Haff's
 * equations with the exact density law; closure_haff.c).
 */
#ifndef HAFF_CLOSURE_H
#define HAFF_CLOSURE_H

#include <stddef.h>

#include "haff_model.h"

#define HAFF_BVP_MAXVAR 4

typedef struct haff_bvp haff_bvp;
struct haff_result;
struct haff_request;

/* The time-dependent energy equation under the hydrostatic constraint, by the method of lines
 * on cells of the closure's coordinate c (relax_mol.c): for each cell, with T differential
 * and the density variable phi algebraic (its equation of state),
 *     (dh/d ln T) (ln T)' + (dh/d phi) phi' = [q(c_lo) - q(c_hi)] / dc - sink,
 * where h is the enthalpy per unit of c (at fixed pressure: the cell's mass is fixed and its
 * pressure is set by the mass above it), q the upward heat flux across a cell face and sink
 * the dissipation per unit of c. The same functions give the steady residual that KINSOL
 * solves, so IDA's steady state and KINSOL's are the same discrete solution. */
typedef struct {
    /* equation of state: 0 when (ln T, phi) is consistent with the pressure at c */
    double (*eos)(const void *par, double c, double lnT, double phi);
    /* phi from the equation of state at (c, ln T) */
    double (*phi_of)(const void *par, double c, double lnT);
    /* heat flux across the face at cf between cells centred at cl < cf < cr */
    double (*flux)(const void *par, double cl, double cr, double lnTl, double lnTr, double phil,
                   double phir);
    /* energy flux from the plate into the first cell (state of the first cell) */
    double (*wall)(const void *par, double lnT, double phi);
    /* dissipation per unit of c, and the enthalpy's derivatives per unit of c (dh/d phi may
     * be 0 with dh/d ln T taken along the equation of state at fixed pressure) */
    double (*sink)(const void *par, double c, double lnT, double phi);
    void (*enthalpy)(const void *par, double c, double lnT, double phi, double *dh_dlnT,
                     double *dh_dphi);
    /* height increment dy/dc at a state, for the profile */
    double (*dydc)(const void *par, double c, double lnT, double phi);
    /* the BVP unknowns at c from a state and heat flux (a guess for KINSOL) */
    void (*to_Y)(const void *par, double c, double lnT, double phi, double q, double *Y);
    /* the height of the theory's wall, and the centre of mass of the rest pile */
    double (*y_wall)(const void *par);
    double (*rest_ycm)(const void *par);
} haff_mol;

/* The density variable of a closure's profile and wall values: rho in units of the rest
 * pile's rho_rest, with the gap s and Haff's length l (HAFF_DENSITY_REST), or the area
 * fraction phi, with the pressure p and the heat flux q (HAFF_DENSITY_PHI). */
typedef enum { HAFF_DENSITY_REST = 0, HAFF_DENSITY_PHI = 1 } haff_density_var;
/* A closure's own validity test: s/d below the scene's `threshold` (HAFF_VALID_GAP), or a
 * Knudsen number below 1 (HAFF_VALID_KNUDSEN); y_fail is where it fails. */
typedef enum { HAFF_VALID_GAP = 0, HAFF_VALID_KNUDSEN = 1 } haff_validity_test;

typedef struct haff_closure {
    const char *name;
    const char *description; /* one line: the `closure` key's help (haff keys) */
    haff_needs needs;        /* which scene keys the model must read */

    /* ---- how its results are named and shown: the commands read these, never its name ---- */
    const char *help; /* its paragraph of `haff solve --help`, lines separated by '\n' */
    haff_density_var density;
    haff_validity_test validity;
    int wall_key; /* the `wall` key can put its wall sigma/2 above the plate's mean position */
    /* haff solve/compare --uncertainty: "key=value" settings, one changed at a time */
    const char *const *variants;
    int nvariants;
    /* Haff's constants fitted to data/md (haff fit --save, embedded at build time) and the
     * name of that file; NULL: nothing to calibrate */
    const char *calibration, *calibration_origin;
    const char *colour; /* its line in haff compare --plot */

    /* ---- the first-order system dY/dc = f(c, Y) on the closure's coordinate c ---- */
    int nvar;    /* unknowns per point, <= HAFF_BVP_MAXVAR */
    int nbottom; /* conditions at the first mesh point; nvar - nbottom at the last */
    /* f = dY/dc at (c, Y); dfdY[i*nvar + j] = d f_i / d Y_j. Return 0, or > 0 if Y is outside
     * the closure's domain (KINSOL then shortens the step). */
    int (*rhs)(const void *par, double c, const double *Y, double *f, double *dfdY);
    /* Boundary residuals at the bottom (top = 0, nbottom of them) or the top (top = 1,
     * nvar - nbottom); dres[i*nvar + j] = d res_i / d Y_j. Same return convention. */
    int (*bc)(const void *par, int top, const double *Y, double *res, double *dres);
    /* An initial guess for Y at c. */
    void (*guess)(const void *par, double c, double *Y);

    /* ---- parameters ---- */
    size_t par_size; /* bytes of the parameter block */
    /* Check the model and derive the parameter block; GV_EINVAL naming the bad key. */
    int (*setup)(const haff_model *m, void *par);
    /* Change the drive x (> 0) of a set-up block: the continuation parameter. */
    void (*set_x)(void *par, double x);
    /* Optional (NULL): the bed's depth as a second continuation parameter, a fraction in
     * (0, 1] of the real bed, and the fraction from which the closure's guess converges (1 if
     * the real bed is shallow enough). */
    void (*set_depth)(void *par, double frac);
    double (*depth_start)(const void *par);
    /* Optional (NULL: the dense output of the shallower bed at the same coordinate): a starting
     * iterate for a step of that continuation, Y[i*nvar ..] at the n points c[i] for the
     * parameters par (the deeper bed) from the solution `from` of the parameters par_from
     * (the shallower one). */
    void (*depth_transfer)(const void *par, const void *par_from, const haff_bvp *from, size_t n,
                           const double *c, double *Y);

    /* ---- discretisation ---- */
    size_t nodes0; /* mesh of the first refinement level */
    /* 0, or the error that nodes0 nodes reach on typical beds: a tighter --tol then starts on
     * the mesh predicted by the order 2k of the collocation (haff_solve.c, first_nodes) */
    double tol0;
    void (*mesh)(const void *par, size_t nodes, double *mesh);
    double (*kinsol_tol)(const void *par);
    /* ln T at a node (c, Y) for the error estimate; NULL: Y[0] is ln T up to a function of c */
    double (*lnT)(const void *par, double c, const double *Y);
    /* Optional (NULL: the whole mesh): the largest mesh coordinate of a node that the profile
     * reports; the error estimate compares the nodes up to it (and y_exp), i.e. what the
     * result contains. */
    double (*report_top)(const void *par);
    /* Optional (NULL): after the first mesh level of a solve converges, move resolution to
     * features of that solution by changing parameters of `mesh` (which stays a function of
     * par alone, so the levels remain nested). Returns 1 if the mesh changed: the solver then
     * solves the first level again on the new mesh before the error control starts. */
    int (*adapt)(void *par, const haff_bvp *b);
    /* The relative accuracy of T below which the closure's discrete solutions from different
     * starts disagree (its conditioning; 0: rounding only): the error estimate's floor. */
    double est_floor;

    /* ---- results ---- */
    /* The expansion of the centre of mass from the converged BVP (dense output). */
    int (*yexp)(const void *par, const haff_bvp *b, double *yexp);
    /* Fill the profile and the scalars of res (everything but the solver statistics and the
     * error estimate) from the converged BVP; out_points > 0 samples uniformly in y. */
    int (*finish)(const void *par, const haff_bvp *b, const struct haff_request *rq,
                  struct haff_result *res);
    /* Closed-form methods (exact, paper) and the rest state x = 0; NULL if the closure has
     * none. */
    int (*closed)(const void *par, const struct haff_request *rq, struct haff_result *res);
    /* Method of lines in time (relax_mol.c); NULL if the closure has none. */
    const haff_mol *mol;
} haff_closure;

/* ---- the registry (haff_registry.c): the one list of closures ---- */

#define HAFF_MAX_CLOSURES 8 /* room for the registry (checked there at compile time) */

/* The closures in the registry's order (that of the `closure` key's choices): i < count. */
size_t haff_closure_count(void);
const haff_closure *haff_closure_at(size_t i);
/* The closure called `name`, or NULL ("auto" is not a closure: haff_request_from_scene). */
const haff_closure *haff_closure_find(const char *name);
/* The closure reads Haff's constants t, r, gamma, a (with d, H, e_wall): its T is in
 * physical units only when they are calibrated. */
int haff_closure_has_constants(const haff_closure *cl);
/* "qi|kinetic|haff|auto": the registry's names and auto (GV_CLOSURE_CHOICES, gv_keys.h). */
const char *haff_closure_choices(void);
/* A scene over the whole schema (gv_scene_alloc_all) with the `closure` key's help installed
 * from the registry (its choices are the schema's, GV_CLOSURES, which the registry is built
 * from; a table not called by its name there is GV_EINTERNAL): every scene haff reads is made
 * here. NULL on failure, error recorded. */
struct gv_scene *haff_scene_alloc(void);

/* closure = auto: the closure chosen when Haff's constants are at their defaults (nothing
 * fitted, physical units), and the one chosen where they are calibrated or a method only it
 * has is asked for. */
const haff_closure *haff_auto_physical(void);
const haff_closure *haff_auto_calibrated(void);
/* Its paragraph of `haff solve --help`, lines separated by '\n'. */
extern const char haff_auto_help[];

/* Three entries of the registry, for the tests and the benchmark's own problems. */
extern const haff_closure haff_closure_qi;
extern const haff_closure haff_closure_kinetic;
extern const haff_closure haff_closure_haff;

#endif
