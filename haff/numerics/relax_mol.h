/* relax_mol.h: time relaxation of the energy equation under the hydrostatic constraint, by
 * the method of lines on cells of the closure's coordinate (haff_mol in haff_closure.h), on
 * SUNDIALS IDA (a DAE: ln T differential, the density variable algebraic through the equation
 * of state, consistent initial values by IDACalcIC), followed by KINSOL on the same discrete
 * steady residual. Used as `haff solve --method relax` and as the globalisation of the BVP
 * when KINSOL and continuation in x fail from the closure's guess (deep beds).
 */
#ifndef HAFF_RELAX_H
#define HAFF_RELAX_H

#include <stddef.h>

#include "haff_closure.h"

typedef struct {
    size_t ncell;
    double *c, *lnT, *phi; /* cell centres and the state there (ncell each) */
    double *face;          /* cell faces (ncell + 1) */
    double *q;             /* heat flux at the faces (ncell + 1) */
    double t_steady;       /* time (s) at which IDA reached the steady state */
    long ida_steps;        /* IDA steps */
    long kinsol_iters;        /* KINSOL iterations of the steady polish */
    double ida_vs_kinsol;  /* max |ln T_IDA - ln T_KINSOL| over the cells */
} haff_relax_state;

/* Relax from the closure's guess (set_x already applied to par) on `ncell` cells whose faces
 * are the closure's mesh of ncell + 1 nodes; the state of the steady solution in *st (arrays
 * malloc'd; haff_relax_free). GV_ECONV if IDA does not reach a steady state. */
int haff_relax(const haff_closure *cl, const void *par, size_t ncell, haff_relax_state *st);
void haff_relax_free(haff_relax_state *st);

/* KINSOL on the steady discrete residual only, from the state in *st (its arrays reused):
 * the steady state of a mesh without the time integration. */
int haff_relax_steady(const haff_closure *cl, const void *par, haff_relax_state *st);

/* Interpolate the relaxed state to BVP unknowns at the nodes of `mesh` (n nodes, cl->nvar
 * values each, into Y). */
void haff_relax_to_bvp(const haff_closure *cl, const void *par, const haff_relax_state *st,
                       const double *mesh, size_t n, double *Y);

#endif
