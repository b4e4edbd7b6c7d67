/* cmd_cycle.c: `haff cycle`, the bed over one vibration cycle (closures/kinetic_cycle.h): the
 * periodic state of the time-dependent kinetic model, phase by phase and cycle-averaged on
 * md's cells in both frames, its energy budget, and with --md DIR the comparison with an md
 * run like for like (the steady kinetic closure beside it). Parse, compute, emit.
 */
#define _POSIX_C_SOURCE 200809L
#include "commands.h"
#include "cmd_cycle.h"
#include "args.h"
#include "bed.h"
#include "compare.h"
#include "cycle_phase.h"
#include "gv_error.h"
#include "gv_mdrun.h"
#include "gv_output.h"
#include "gv_scene.h"
#include "gv_util.h"
#include "haff_solve.h"
#include "kinetic_cycle.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

typedef struct {
    haff_cycle_opts o;
    long cells, max_periods, bins, per_bin;
    const char *method, *start, *md, *out, *jacobian, *linear;
    int json, plot, phase;
    double x_to;
    long points;
} cycle_args;

typedef struct {
    cycle_args a;
    gv_scene *sc;
    haff_request rq;
    haff_result steady;
    int have_steady;
    haff_result same; /* the steady closure with the cycle's net plate input (wall_flux) */
    int have_same;
    haff_cycle_result cy;
    gv_mdrun md[2]; /* lab and plate frames, pooled T (T_internal read beside) */
    gv_mdrun mdi[2];
    int have_md;
    gv_mdphase ph; /* md's phase-resolved fields (--phase) */
    int have_phase;
} cycle_job;

#define CYCLE_NOPT 18

static void cycle_table(cycle_args *a, gv_opt t[CYCLE_NOPT])
{
    const gv_opt tab[CYCLE_NOPT] = {
        {"--cells", NULL, GV_OPT_LONG, &a->cells, 8, 100000, 0, NULL, "N",
         "cells of the Lagrangian mass grid (default 50)"},
        {"--grading", NULL, GV_OPT_REAL, &a->o.grading, 0, 1, GV_OPT_LO_CLOSED | GV_OPT_HI_OPEN,
         NULL, "G", "end cells 1 - G times the mean mass (default 0.8)"},
        {"--rtol", NULL, GV_OPT_REAL, &a->o.rtol, 1e-12, 1e-2, GV_OPT_LO_CLOSED, NULL, "R",
         "IDA's relative tolerance (default 1e-8)"},
        {"--tol", NULL, GV_OPT_REAL, &a->o.tol, 0, 1, 0, NULL, "T",
         "periodic state: largest change over a period of ln(phi_c/phi - 1), ln T and u/(2 pi A f) "
         "(default 1e-6)"},
        {"--max-periods", NULL, GV_OPT_LONG, &a->max_periods, 1, 100000, 0, NULL, "N",
         "periods allowed (default 400)"},
        {"--method", NULL, GV_OPT_TEXT, &a->method, 0, 0, 0, NULL, "M",
         "anderson (default), periods or newton: how the periodic state is found"},
        {"--jacobian", NULL, GV_OPT_TEXT, &a->jacobian, 0, 0, 0, NULL, "J",
         "analytic (default) or dq (IDA's difference quotients over the band): IDA's Jacobian"},
        {"--linear", NULL, GV_OPT_TEXT, &a->linear, 0, 0, 0, NULL, "L",
         "block (default: block-tridiagonal LU, a cell's 3 unknowns a block) or band "
         "(SUNDIALS' band LU): IDA's linear solver"},
        {"--start", NULL, GV_OPT_TEXT, &a->start, 0, 0, 0, NULL, "S",
         "steady (the kinetic closure's profile, default) or isothermal"},
        {"--phase-bins", NULL, GV_OPT_LONG, &a->bins, 1, 1000, 0, NULL, "N",
         "phase bins of the phase-resolved output (default: the scene's phase_bins)"},
        {"--samples-per-bin", NULL, GV_OPT_LONG, &a->per_bin, 1, 1000, 0, NULL, "N",
         "states sampled per phase bin (default 10)"},
        {"--md", NULL, GV_OPT_TEXT, &a->md, 0, 0, 0, NULL, "DIR",
         "compare with this md run like for like (its recorded scene replaces the keys given)"},
        {"-o", NULL, GV_OPT_TEXT, &a->out, 0, 0, 0, NULL, "DIR",
         "write cycle_phase.csv, cycle_cells.csv, cycle_cells_phase.csv, summary.json there"},
        {"--json", NULL, GV_OPT_FLAG, &a->json, 0, 0, 0, NULL, NULL,
         "print summary.json instead of the table"},
        {"--plot", NULL, GV_OPT_FLAG, &a->plot, 0, 0, 0, NULL, NULL,
         "with -o: also cycle.png, phi and T against phase and height (gnuplot); with --phase "
         "also phase.png, the bottom cell and y_cm against phase beside md's"},
        {"--x-to", NULL, GV_OPT_REAL, &a->x_to, 0, 1e4, 0, NULL, "X",
         "a sweep in x = A f at the scene's f, from its x to X (with --points), each point "
         "started from the last one's periodic state"},
        {"--points", NULL, GV_OPT_LONG, &a->points, 2, 100000, 0, NULL, "N",
         "points of the sweep (with --x-to; -o DIR then writes cycle_sweep.csv)"},
        {"--phase", NULL, GV_OPT_FLAG, &a->phase, 0, 0, 0, NULL, NULL,
         "with --md: the bottom cell (phi, vy, T, T_internal) and y_cm phase bin by phase bin "
         "against md's phase-resolved fields (phase.csv), both frames, with rms differences"},
    };
    memcpy(t, tab, sizeof tab);
}

static void help_text(void)
{
    cycle_args a;
    gv_opt t[CYCLE_NOPT];
    cycle_table(&a, t);
    printf("usage: haff cycle [options] [--scene FILE]... [--set key=value]... [--key value]\n"
           "\n"
           "The bed over one vibration cycle: the time-dependent kinetic model (revised Enskog\n"
           "coefficients of the kinetic closure with their shear and bulk viscosities, on a\n"
           "Lagrangian mass grid; the plate moves as A sin(2 pi f t), the top is free), taken on\n"
           "SUNDIALS IDA to its periodic state. Needs A and f (not x alone). Prints y_exp (the\n"
           "cycle-averaged centre of mass above the theory's rest pile), the bottom cell of\n"
           "cell_h in both frames, the energy budget of one period and the solve's cost; with\n"
           "--md DIR, md's values beside it and the steady kinetic closure's (haff/README.md,\n"
           "section 5.7).\n\n");
    gv_opt_help(stdout, t, CYCLE_NOPT);
    printf("  -h, --help             this text\n"
           "Exit status: 0 ok, 1 failure (I/O), 2 bad input, 3 no periodic state within\n"
           "--max-periods (the last state is written, converged = false).\n");
}

/* Options, the scene and the checks of the values: nothing solved. */
static int haff_cycle_parse(int argc, char **argv, cycle_job *J, int *help)
{
    cycle_args *a = &J->a;
    haff_cycle_opts_default(&a->o);
    a->o.ncell = 50;
    a->o.rtol = 1e-8;
    a->o.method = HAFF_CYCLE_ANDERSON;
    a->cells = 50;
    a->max_periods = 400;
    a->per_bin = 10;
    a->bins = 0;
    a->method = "anderson";
    a->start = "steady";
    a->jacobian = "analytic";
    a->linear = "block";
    gv_opt own[CYCLE_NOPT];
    cycle_table(a, own);
    haff_scene_opts s;
    int rc = haff_args_table(&s, J->sc, own, CYCLE_NOPT);
    if (rc) return rc;
    rc = haff_args_parse(argc, argv, &s, "haff cycle", help);
    haff_args_free(&s);
    if (rc || *help) return rc;
    if (!strcmp(a->method, "anderson"))
        a->o.method = HAFF_CYCLE_ANDERSON;
    else if (!strcmp(a->method, "periods"))
        a->o.method = HAFF_CYCLE_PERIODS;
    else if (!strcmp(a->method, "newton"))
        a->o.method = HAFF_CYCLE_NEWTON;
    else
        return GV_FAIL(GV_EINVAL, "--method %s: expected anderson, periods or newton", a->method);
    if (strcmp(a->jacobian, "analytic") && strcmp(a->jacobian, "dq"))
        return GV_FAIL(GV_EINVAL, "--jacobian %s: expected analytic or dq", a->jacobian);
    a->o.dq_jacobian = !strcmp(a->jacobian, "dq");
    if (strcmp(a->linear, "block") && strcmp(a->linear, "band"))
        return GV_FAIL(GV_EINVAL, "--linear %s: expected block or band", a->linear);
    a->o.band_lu = !strcmp(a->linear, "band");
    if (strcmp(a->start, "steady") && strcmp(a->start, "isothermal"))
        return GV_FAIL(GV_EINVAL, "--start %s: expected steady or isothermal", a->start);
    if (a->out && !*a->out) return GV_FAIL(GV_EINVAL, "-o needs a directory name");
    if (a->plot && !a->out) return GV_FAIL(GV_EINVAL, "--plot needs -o DIR (cycle.png goes there)");
    if (a->phase && !a->md) return GV_FAIL(GV_EINVAL, "--phase needs --md DIR (md's phase.csv)");
    if ((a->x_to > 0) != (a->points > 0))
        return GV_FAIL(GV_EINVAL, "a sweep needs both --x-to and --points");
    if (a->points && (a->md || a->phase || a->plot || a->json))
        return GV_FAIL(GV_EINVAL, "--points (a sweep) does not go with --md, --phase, --plot or "
                                  "--json");
    if (a->plot && system("command -v gnuplot >/dev/null 2>&1") != 0)
        return GV_FAIL(GV_EINVAL, "--plot: gnuplot was not found on PATH (install gnuplot-nox, "
                                  "or leave --plot out)");
    a->o.ncell = (size_t)a->cells;
    a->o.max_periods = (int)a->max_periods;
    a->o.per_bin = (int)a->per_bin;
    return GV_OK;
}

int haff_cycle_check_args(int argc, char **argv, int *help)
{
    cycle_job J;
    memset(&J, 0, sizeof J);
    if (!(J.sc = haff_scene_alloc())) return GV_FAIL(GV_ENOMEM, "out of memory");
    int rc = haff_cycle_parse(argc, argv, &J, help);
    gv_scene_free(J.sc);
    return rc;
}

/* The md run's scene, then the request (closure kinetic) and the phase bins and cells. */
static int cycle_setup(cycle_job *J)
{
    int rc;
    if (J->a.md) {
        const char *fr[2] = {"lab", "plate"};
        for (int f = 0; f < 2; f++)
            if ((rc = gv_mdrun_read_view(J->a.md, fr[f], "pooled", &J->md[f])) ||
                (rc = gv_mdrun_read_view(J->a.md, fr[f], "internal", &J->mdi[f])))
                return rc;
        J->have_md = 1;
        if ((rc = gv_mdrun_apply_scene(&J->md[0], J->sc))) return rc;
        if (J->a.phase) {
            if ((rc = gv_mdrun_phase(J->a.md, &J->ph))) return rc;
            J->have_phase = 1;
        }
    }
    if (gv_scene_has(J->sc, "wall_flux"))
        return GV_FAIL(GV_EINVAL, "wall_flux: haff cycle's energy enters as the plate's work; the "
                                  "key gives the steady closure its input (haff solve), and haff "
                                  "cycle solves it with its own (the column 'same input')");
    if ((rc = gv_scene_set(J->sc, "closure", haff_closure_kinetic.name,
                           "haff cycle (kinetic model)")) ||
        (rc = gv_scene_set(J->sc, "method", "bvp", "haff cycle (steady start)")) ||
        (rc = haff_request_from_scene(J->sc, &J->rq)))
        return rc;
    J->a.o.nphase = J->a.bins ? (int)J->a.bins : (int)gv_scene_int(J->sc, "phase_bins");
    if (J->have_phase) {
        if (J->a.bins && (size_t)J->a.bins != J->ph.nbin)
            return GV_FAIL(GV_EINVAL, "--phase-bins %ld: md's phase.csv has %zu bins", J->a.bins,
                           J->ph.nbin);
        J->a.o.nphase = (int)J->ph.nbin;
    }
    J->a.o.cell_h = gv_scene_real(J->sc, "cell_h");
    if (J->a.out) { /* a new directory where one can be made, or an existing one */
        struct stat st;
        char probe[4096];
        int exists = stat(J->a.out, &st) == 0, is_dir = exists && S_ISDIR(st.st_mode);
        if (exists && !is_dir)
            return GV_FAIL(GV_EINVAL, "-o %s: exists and is not a directory", gv_esc(J->a.out));
        snprintf(probe, sizeof probe, "%s/summary.json", J->a.out);
        if ((rc = gv_check_output_path(is_dir ? probe : J->a.out, "-o"))) return rc;
    }
    return GV_OK;
}

/* ---- compute ---- */

static int cycle_compute(cycle_job *J)
{
    int rc = haff_solve(&J->rq, &J->steady);
    J->have_steady = rc == GV_OK;
    if (rc && rc != GV_ECONV) return rc;
    const haff_result *start = !strcmp(J->a.start, "steady") && J->have_steady ? &J->steady : NULL;
    rc = haff_cycle_solve(&J->rq.model, &J->a.o, start, &J->cy);
    if (rc == GV_ECONV && J->cy.periods > 0) rc = GV_OK; /* not periodic: written */
    if (rc) return rc;
    /* the steady closure given the same net input as the cycle's plate (README 5.7): the
     * difference left is the time dependence's, not the plates' */
    haff_request same = J->rq;
    same.model.wall_flux = J->cy.plate_flux;
    if (same.model.wall_flux > 0) {
        int rs = haff_solve(&same, &J->same);
        J->have_same = rs == GV_OK;
        if (rs) /* a column beside the cycle's answer: its failure costs only the column */
            fprintf(stderr, "haff cycle: note: no steady bed for the same input (%s); the "
                            "column is left empty\n",
                    gv_errmsg());
    }
    return GV_OK;
}

/* ---- the quantities compared ---- */

enum { Q_YEXP, Q_BEDT, Q_LPHI, Q_LT, Q_LTI, Q_PPHI, Q_PT, Q_PTI, NQUANT };
static const char *const qname[NQUANT] = {
    "y_exp (cm, centre of mass)", "bed T (mass-weighted)",  "lab   cell0 phi",
    "lab   cell0 T pooled",       "lab   cell0 T internal", "plate cell0 phi",
    "plate cell0 T pooled",       "plate cell0 T internal"};
static const char *const qkey[NQUANT] = {"y_exp",
                                         "bed_T",
                                         "lab_phi_cell0",
                                         "lab_T_cell0",
                                         "lab_T_internal_cell0",
                                         "plate_phi_cell0",
                                         "plate_T_cell0",
                                         "plate_T_internal_cell0"};

static void cycle_values(const haff_cycle_result *r, double *v)
{
    long k = haff_cycle_cell_at(r, 0);
    double sp = 0, spt = 0;
    for (size_t i = 0; i < r->mcell; i++)
        if (r->lab.phi[i] > 0 && isfinite(r->lab.T[i])) {
            sp += r->lab.phi[i];
            spt += r->lab.phi[i] * r->lab.T[i];
        }
    v[Q_YEXP] = r->y_exp;
    v[Q_BEDT] = spt / sp;
    v[Q_LPHI] = k >= 0 ? r->lab.phi[k] : NAN;
    v[Q_LT] = k >= 0 ? r->lab.T[k] : NAN;
    v[Q_LTI] = k >= 0 ? r->lab.T_int[k] : NAN;
    v[Q_PPHI] = k >= 0 ? r->plate.phi[k] : NAN;
    v[Q_PT] = k >= 0 ? r->plate.T[k] : NAN;
    v[Q_PTI] = k >= 0 ? r->plate.T_int[k] : NAN;
}

/* A steady closure's profile s (have: solved) on the same cells (its y from its wall in both
 * frames, as haff compare; its T has no coherent part: pooled = internal). */
static void steady_values(const cycle_job *J, const haff_result *s, int have, double *v)
{
    for (int q = 0; q < NQUANT; q++) v[q] = NAN;
    if (!have) return;
    double h = J->cy.cell_h, phi, T, sp = 0, spt = 0;
    v[Q_YEXP] = s->y_exp;
    for (int k = 0; k < 1000; k++)
        if (haff_cell_mean(s->y, s->phi, s->T, s->n, k * h, (k + 1) * h, &phi, &T)) {
            sp += phi;
            spt += phi * T;
        }
    v[Q_BEDT] = sp > 0 ? spt / sp : NAN;
    if (haff_cell_mean(s->y, s->phi, s->T, s->n, 0, h, &phi, &T))
        v[Q_LPHI] = v[Q_PPHI] = phi, v[Q_LT] = v[Q_LTI] = v[Q_PT] = v[Q_PTI] = T;
}

/* md's values with their sem (bed T's sem from the cells' sems, added in quadrature). */
static void md_values(const cycle_job *J, double *v, double *e)
{
    const gv_mdrun *L = &J->md[0];
    double sp = 0, spt = 0, var = 0;
    for (size_t i = 0; i < L->ncell; i++)
        if (L->rho[i] > 0 && isfinite(L->T[i])) {
            sp += L->rho[i];
            spt += L->rho[i] * L->T[i];
            if (isfinite(L->T_sem[i])) var += pow(L->rho[i] * L->T_sem[i], 2);
        }
    v[Q_YEXP] = L->y_exp.mean, e[Q_YEXP] = L->y_exp.sem;
    v[Q_BEDT] = spt / sp, e[Q_BEDT] = sqrt(var) / sp;
    v[Q_LPHI] = L->rho0.mean, e[Q_LPHI] = L->rho0.sem;
    v[Q_LT] = L->T0.mean, e[Q_LT] = L->T0.sem;
    v[Q_LTI] = J->mdi[0].T0.mean, e[Q_LTI] = J->mdi[0].T0.sem;
    v[Q_PPHI] = J->md[1].rho0.mean, e[Q_PPHI] = J->md[1].rho0.sem;
    v[Q_PT] = J->md[1].T0.mean, e[Q_PT] = J->md[1].T0.sem;
    v[Q_PTI] = J->mdi[1].T0.mean, e[Q_PTI] = J->mdi[1].T0.sem;
}

/* ---- emit ---- */

static const char *method_name(haff_cycle_method m)
{
    return m == HAFF_CYCLE_NEWTON ? "newton" : m == HAFF_CYCLE_ANDERSON ? "anderson" : "periods";
}

static void print_table(const cycle_job *J)
{
    const haff_cycle_result *r = &J->cy;
    const haff_model *m = &J->rq.model;
    printf("haff cycle: N = %g, W = %g, A = %g cm, f = %g Hz (x = %g cm/s); %zu cells, %s: %s "
           "after %d periods (change %.2g), %.3g s\n",
           m->N, m->W, m->A, m->f, m->x, r->ncell, method_name(r->method),
           r->converged ? "periodic" : "NOT periodic", r->periods, r->change, r->seconds);
    printf("energy per period (erg/cm): plate work %.6g, plate loss %.6g, dissipation %.6g, "
           "change %.3g; the budget closes to %.2g\n",
           r->work, r->wall_loss, r->dissipation, r->dE, r->budget);
    printf("net input (work - loss) f = %.6g erg/(cm s): the steady closure's wall_flux in the "
           "column 'same input'",
           r->plate_flux);
    const gv_ms *pw = J->have_md ? &J->md[0].plate_power : NULL;
    if (pw && isfinite(pw->mean))
        printf("; md's plate power into the grains %.6g +- %.2g (cycle/md - 1: %+.1f%%)",
               pw->mean, pw->sem, 100 * (r->plate_flux / pw->mean - 1));
    printf("\n");
    double c[NQUANT], s[NQUANT], s2[NQUANT], v[NQUANT], e[NQUANT];
    cycle_values(r, c);
    steady_values(J, &J->steady, J->have_steady, s);
    steady_values(J, &J->same, J->have_same, s2);
    if (J->have_md) md_values(J, v, e);
    printf("%-28s %-20s %10s %10s %10s", "quantity", J->have_md ? "md (+- sem)" : "", "cycle",
           "steady", "same input");
    if (J->have_md) printf(" %11s %11s %11s", "cycle/md-1", "steady/md-1", "same/md-1");
    printf("\n");
    for (int q = 0; q < NQUANT; q++) {
        char md[32] = "";
        if (J->have_md) snprintf(md, sizeof md, "%.4g +- %.2g", v[q], e[q]);
        printf("%-28s %-20s %10.4g %10.4g %10.4g", qname[q], md, c[q], s[q], s2[q]);
        if (J->have_md)
            printf(" %+10.1f%% %+10.1f%% %+10.1f%%", 100 * (c[q] / v[q] - 1),
                   100 * (s[q] / v[q] - 1), 100 * (s2[q] / v[q] - 1));
        printf("\n");
    }
    printf("(cell0: [0, %g) cm; lab: y from the plate's mean position, plate: from the plate; "
           "md's y_exp and the theory's are both mass-weighted, each from its own rest pile; "
           "steady: the kinetic closure with its moving-wall input, same input: with the "
           "cycle's net input)\n",
           r->cell_h);
}

static int add_cells_json(cJSON *o, const char *name, const haff_cycle_cells *f, long k)
{
    cJSON *c = cJSON_AddObjectToObject(o, name);
    if (!c) return GV_ENOMEM;
    double v[4] = {f->phi[k], f->vy[k], f->T[k], f->T_int[k]};
    const char *nm[4] = {"phi", "vy", "T", "T_internal"};
    for (int i = 0; i < 4; i++)
        if (!(isfinite(v[i]) ? cJSON_AddNumberToObject(c, nm[i], v[i])
                             : cJSON_AddNullToObject(c, nm[i])))
            return GV_ENOMEM;
    return GV_OK;
}

/* Longer than 80 lines on purpose: the summary's fields, in the order of the README. */
static cJSON *build_json(const cycle_job *J, const gv_provenance *pv)
{
    const haff_cycle_result *r = &J->cy;
    cJSON *o = cJSON_CreateObject(), *pr = gv_provenance_json(pv);
    if (!o || !pr) {
        cJSON_Delete(o);
        cJSON_Delete(pr);
        return NULL;
    }
    cJSON_AddItemToObject(o, "provenance", pr);
    const haff_model *m = &J->rq.model;
    cJSON_AddNumberToObject(o, "A", m->A);
    cJSON_AddNumberToObject(o, "f", m->f);
    cJSON_AddNumberToObject(o, "x", m->x);
    cJSON_AddStringToObject(o, "method", method_name(r->method));
    cJSON_AddStringToObject(o, "start", J->a.start);
    cJSON_AddNumberToObject(o, "cells", (double)r->ncell);
    cJSON_AddNumberToObject(o, "rtol", J->a.o.rtol);
    cJSON_AddNumberToObject(o, "tol", J->a.o.tol);
    cJSON_AddBoolToObject(o, "converged", r->converged);
    cJSON_AddNumberToObject(o, "periods", r->periods);
    cJSON_AddNumberToObject(o, "kinsol_iters", r->newton_iters);
    cJSON_AddNumberToObject(o, "change", r->change);
    cJSON_AddNumberToObject(o, "ida_steps", (double)r->steps);
    cJSON_AddNumberToObject(o, "residual_evals", (double)r->res_evals);
    cJSON_AddStringToObject(o, "jacobian", J->a.jacobian);
    cJSON_AddStringToObject(o, "linear_solver", J->a.linear);
    cJSON_AddNumberToObject(o, "jacobian_evals", (double)r->jac_evals);
    cJSON_AddNumberToObject(o, "solve_seconds", r->seconds);
    cJSON_AddNumberToObject(o, "y_cm", r->y_cm);
    cJSON_AddNumberToObject(o, "y_cm_rest", r->y_cm_rest);
    cJSON_AddNumberToObject(o, "y_exp", r->y_exp);
    cJSON_AddStringToObject(o, "y_exp_convention",
                            "mass-weighted centre of mass averaged over the cycle, minus the "
                            "theory's rest pile (wall + H/2); lab frame");
    gv_json_add_array(o, "y_cm_phase", r->ycm_b, (size_t)r->nphase);
    cJSON *b = cJSON_AddObjectToObject(o, "energy_per_period");
    if (b) {
        cJSON_AddNumberToObject(b, "plate_work", r->work);
        cJSON_AddNumberToObject(b, "plate_loss", r->wall_loss);
        cJSON_AddNumberToObject(b, "dissipation", r->dissipation);
        cJSON_AddNumberToObject(b, "energy_change", r->dE);
        cJSON_AddNumberToObject(b, "relative_imbalance", r->budget);
    }
    cJSON_AddNumberToObject(o, "plate_flux_net", r->plate_flux);
    cJSON_AddStringToObject(o, "plate_flux_net_convention",
                            "(plate work - plate loss) f, erg/(cm s) per unit width: the "
                            "steady closure's wall_flux of the comparison's same_input");
    if (J->have_steady && J->steady.q && J->steady.n > 0)
        cJSON_AddNumberToObject(o, "steady_plate_flux", J->steady.q[0]);
    if (J->have_md && isfinite(J->md[0].plate_power.mean))
        gv_json_add_mean_sem(o, "md_plate_power", J->md[0].plate_power.mean,
                             J->md[0].plate_power.sem);
    long k = haff_cycle_cell_at(r, 0);
    if (k >= 0 && (add_cells_json(o, "bottom", &r->lab, k) ||
                   add_cells_json(o, "bottom_plate", &r->plate, k))) {
        cJSON_Delete(o);
        return NULL;
    }
    double c[NQUANT], s[NQUANT], s2[NQUANT], v[NQUANT], e[NQUANT];
    cycle_values(r, c);
    steady_values(J, &J->steady, J->have_steady, s);
    steady_values(J, &J->same, J->have_same, s2);
    cJSON *cmp = cJSON_AddObjectToObject(o, "compare");
    if (J->have_md) md_values(J, v, e);
    for (int q = 0; cmp && q < NQUANT; q++) {
        cJSON *x = cJSON_AddObjectToObject(cmp, qkey[q]);
        if (!x) break;
        cJSON_AddNumberToObject(x, "cycle", isfinite(c[q]) ? c[q] : 0);
        if (isfinite(s[q])) cJSON_AddNumberToObject(x, "steady", s[q]);
        if (isfinite(s2[q])) cJSON_AddNumberToObject(x, "same_input", s2[q]);
        if (J->have_md) gv_json_add_mean_sem(x, "md", v[q], e[q]);
    }
    if (J->have_md) cJSON_AddStringToObject(o, "md_run", J->a.md);
    if (J->have_phase) {
        haff_phase_cmp pc = {&J->ph, &J->cy, J->md[0].y_cm_rest.mean};
        haff_phase_json(o, &pc);
    }
    return o;
}

static void num(FILE *f, double v)
{
    isfinite(v) ? fprintf(f, ",%.10g", v) : fprintf(f, ",");
}

static void write_phase(FILE *f, const haff_cycle_result *r)
{
    fprintf(f,
            "# the periodic state on the mass grid: cell j at phase (k + 1/2)/%zu of the cycle "
            "(plate at A sin(2 pi phase)); y of the cell's centre from the plate's mean "
            "position (cm), area fraction, velocity (cm/s), T per unit mass (cm^2/s^2), "
            "pressure (dyn/cm)\n",
            r->nsample);
    fprintf(f, "k,phase,j,y,phi,u,T,p\n");
    for (size_t k = 0; k < r->nsample; k++)
        for (size_t j = 0; j < r->ncell; j++) {
            size_t i = k * r->ncell + j;
            fprintf(f, "%zu,%.6f,%zu", k, r->phase[k], j);
            num(f, r->y[i]);
            num(f, r->phi[i]);
            num(f, r->u[i]);
            num(f, r->T[i]);
            num(f, r->p[i]);
            fputc('\n', f);
        }
}

static void write_cells(FILE *f, const haff_cycle_result *r, int per_bin)
{
    fprintf(f,
            "# fixed cells of %g cm, md's definitions (md/README.md): lab frame y from the "
            "plate's mean position, plate frame y from the plate; phi area fraction, vy "
            "mass-weighted mean velocity, T pooled, T_internal about each phase bin's mean "
            "velocity%s\n",
            r->cell_h,
            per_bin ? "; bin b covers phases [b, b + 1)/phase_bins, its T about the "
                      "cycle-mean velocity"
                    : "; averaged over the cycle");
    fprintf(f, per_bin ? "frame,bin,y_lo,y_hi,phi,vy,T,T_internal\n"
                       : "frame,y_lo,y_hi,phi,vy,T,T_internal\n");
    const haff_cycle_cells *fr[2] = {&r->lab, &r->plate};
    const char *nm[2] = {"lab", "plate"};
    int nb = per_bin ? r->nphase : 1;
    for (int x = 0; x < 2; x++)
        for (size_t k = 0; k < r->mcell; k++)
            for (int b = 0; b < nb; b++) {
                double ylo = (double)(r->k_first + (long)k) * r->cell_h;
                size_t i = k * (size_t)r->nphase + (size_t)b;
                const haff_cycle_cells *c = fr[x];
                if (per_bin)
                    fprintf(f, "%s,%d,%.10g,%.10g", nm[x], b, ylo, ylo + r->cell_h);
                else
                    fprintf(f, "%s,%.10g,%.10g", nm[x], ylo, ylo + r->cell_h);
                num(f, per_bin ? c->phi_b[i] : c->phi[k]);
                num(f, per_bin ? c->vy_b[i] : c->vy[k]);
                num(f, per_bin ? c->T_b[i] : c->T[k]);
                num(f, per_bin ? c->T_int_b[i] : c->T_int[k]);
                fputc('\n', f);
            }
}

/* Run the gnuplot command line cmd, its PNG read from its standard output into the open
 * atomic file png; the data file dat is removed either way. */
static int gnuplot_png(const char *cmd, const char *dat, gv_afile *png, const char *name)
{
    fflush(NULL);
    FILE *pp = popen(cmd, "r"), *out = gv_afile_stream(png);
    if (!pp) {
        unlink(dat);
        return GV_FAIL(GV_EIO, "--plot: cannot run gnuplot for %s", name);
    }
    unsigned char buf[8192], head[4] = {0};
    size_t got, total = 0;
    while ((got = fread(buf, 1, sizeof buf, pp)) > 0) {
        if (total == 0 && got >= 4) memcpy(head, buf, 4);
        fwrite(buf, 1, got, out);
        total += got;
    }
    int st = pclose(pp);
    unlink(dat);
    if (st != 0 || total < 8 || memcmp(head, "\x89PNG", 4))
        return GV_FAIL(GV_EIO, "--plot: gnuplot failed for %s (status %d, %zu bytes, not a PNG)",
                       name, st, total);
    return GV_OK;
}

/* The space-time figure: phi and T (log scale) against phase and height, from the state on
 * the mass grid (one block per sample, so that pm3d draws the Lagrangian cells as they
 * move), drawn by gnuplot into the open atomic file png. */
static int plot_cycle(const haff_cycle_result *r, gv_afile *png)
{
    char dat[64] = "/tmp/haff-cycle-XXXXXX", cmd[512];
    int fd = mkstemp(dat);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) return GV_FAIL(GV_EIO, "--plot: cannot create the figure's data file");
    for (size_t k = 0; k < r->nsample; k++) {
        for (size_t j = 0; j < r->ncell; j++) {
            size_t i = k * r->ncell + j;
            fprintf(f, "%.6f %.8g %.8g %.8g\n", r->phase[k], r->y[i], r->phi[i], r->T[i]);
        }
        fprintf(f, "\n");
    }
    if (ferror(f) | (fclose(f) != 0)) {
        unlink(dat);
        return GV_FAIL(GV_EIO, "--plot: error writing the figure's data file");
    }
    snprintf(cmd, sizeof cmd,
             "gnuplot -e \"set term pngcairo size 1100,480; set multiplot layout 1,2; "
             "set view map; set xlabel 'phase of the cycle'; set ylabel 'y (cm)'; "
             "set yrange [%g:%g]; set xrange [0:1]; unset key; set pm3d map; "
             "set title 'area fraction'; splot '%s' u 1:2:3 w pm3d; "
             "set logscale cb; set format cb '%%g'; set title 'T (cm^2/s^2)'; splot '%s' u 1:2:4 w "
             "pm3d\"",
             (double)r->k_first * r->cell_h, 2.5 * r->y_cm + r->cell_h, dat, dat);
    return gnuplot_png(cmd, dat, png, "cycle.png");
}

/* The phase-resolved comparison drawn (--phase --plot): six panels against phase, md with its
 * error bars and the cycle as a line. */
static int plot_phase(const cycle_job *J, gv_afile *png)
{
    static const int panel[6][2] = {{0, HAFF_PQ_PHI}, {0, HAFF_PQ_VY}, {0, HAFF_PQ_T},
                                    {1, HAFF_PQ_PHI}, {1, HAFF_PQ_TI}, {0, HAFF_PQ_YCM}};
    haff_phase_cmp pc = {&J->ph, &J->cy, J->md[0].y_cm_rest.mean};
    static const char *const title[6] = {
        "lab: bottom cell phi",          "lab: bottom cell vy (cm/s)",
        "lab: bottom cell T pooled",     "plate: bottom cell phi",
        "plate: bottom cell T internal", "lab: centre of mass above rest (cm)"};
    char dat[64] = "/tmp/haff-phase-XXXXXX", cmd[4096];
    int fd = mkstemp(dat);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) return GV_FAIL(GV_EIO, "--plot: cannot create the figure's data file");
    for (size_t b = 0; b < J->ph.nbin; b++) {
        fprintf(f, "%.6f", (b + 0.5) / (double)J->ph.nbin);
        for (int k = 0; k < 6; k++) {
            gv_ms md;
            double th;
            haff_phase_pair(&pc, panel[k][0], panel[k][1], b, &md, &th);
            fprintf(f, isfinite(md.mean) ? " %.8g" : " NaN", md.mean);
            fprintf(f, isfinite(md.sem) ? " %.8g" : " 0", md.sem);
            fprintf(f, isfinite(th) ? " %.8g" : " NaN", th);
        }
        fprintf(f, "\n");
    }
    if (ferror(f) | (fclose(f) != 0)) {
        unlink(dat);
        return GV_FAIL(GV_EIO, "--plot: error writing the figure's data file");
    }
    int n = snprintf(cmd, sizeof cmd,
                     "gnuplot -e \"set term pngcairo size 1200,700; set multiplot layout 2,3; "
                     "set xrange [0:1]; set xlabel 'phase'; set key top right; set datafile "
                     "missing 'NaN';");
    for (int k = 0; k < 6; k++)
        n += snprintf(cmd + n, sizeof cmd - (size_t)n,
                      " set title '%s'; plot '%s' u 1:%d:%d w yerr pt 7 ps 0.6 t 'md', '' u 1:%d "
                      "w l lw 2 t 'cycle';",
                      title[k], dat, 2 + 3 * k, 3 + 3 * k, 4 + 3 * k);
    snprintf(cmd + n, sizeof cmd - (size_t)n, "\"");
    return gnuplot_png(cmd, dat, png, "phase.png");
}

/* The three tables and summary.json in DIR, as one set. */
static int write_outputs(const cycle_job *J, const gv_provenance *pv, const char *json)
{
    int rc = gv_mkdir(J->a.out);
    if (rc) return rc;
    const char *names[6] = {"cycle_phase.csv", "cycle_cells.csv", "cycle_cells_phase.csv",
                            "summary.json",    "cycle.png",       "phase.png"};
    gv_afile *af[6] = {NULL};
    char path[4096];
    int nf = J->a.plot ? (J->have_phase ? 6 : 5) : 4;
    for (int i = 0; i < nf; i++) {
        snprintf(path, sizeof path, "%s/%s", J->a.out, names[i]);
        if (!(af[i] = gv_afile_open(path))) {
            for (int k = 0; k < i; k++) gv_afile_abort(af[k]);
            return GV_EIO;
        }
        FILE *f = gv_afile_stream(af[i]);
        if (i < 3) gv_provenance_write_csv(f, pv);
        if (i == 0) write_phase(f, &J->cy);
        if (i == 1 || i == 2) write_cells(f, &J->cy, i == 2);
        if (i == 3) fprintf(f, "%s\n", json);
        if ((i == 4 && (rc = plot_cycle(&J->cy, af[4]))) ||
            (i == 5 && (rc = plot_phase(J, af[5])))) {
            for (int k = 0; k <= i; k++) gv_afile_abort(af[k]);
            return rc;
        }
    }
    return gv_afile_commit_set(af, (size_t)nf);
}

/* ---- a sweep in x (--x-to, --points) ---- */

/* Longer than 80 lines on purpose: the points, each from the last one's periodic state, the
 * table and the CSV share one loop and one cleanup path. */
static int cycle_sweep(cycle_job *J, int argc, char **argv)
{
    haff_model m = J->rq.model;
    double x0 = m.x, x1 = J->a.x_to, f = m.f;
    long np = J->a.points;
    gv_afile *af = NULL;
    char path[4096];
    int rc = GV_OK;
    if (J->a.out) {
        if ((rc = gv_mkdir(J->a.out))) return rc;
        snprintf(path, sizeof path, "%s/cycle_sweep.csv", J->a.out);
        if (!(af = gv_afile_open(path))) return GV_EIO;
        gv_provenance pv = {"haff cycle", argc, argv, J->sc, GV_USE_HAFF};
        gv_provenance_write_csv(gv_afile_stream(af), &pv);
        fprintf(
            gv_afile_stream(af),
            "# a sweep in x = A f at f = %g Hz, each point started from the last one's "
            "periodic state (the first from the steady kinetic closure); conventions as "
            "haff cycle's summary.json\n"
            "x,A,f,y_exp,bed_T,lab_phi_cell0,lab_T_cell0,plate_phi_cell0,plate_T_internal_cell0,"
            "periods,converged,solve_seconds\n",
            f);
    }
    printf("haff cycle sweep: f = %g Hz, x = %g .. %g cm/s, %ld points, %zu cells, %s\n", f, x0, x1,
           np, J->a.o.ncell, method_name(J->a.o.method));
    printf("%10s %10s %10s %10s %10s %10s %8s %9s\n", "x", "A", "y_exp", "bed_T", "plate_phi0",
           "plate_Ti0", "periods", "seconds");
    double *warm = NULL, t0 = gv_now();
    size_t nwarm = 0;
    int all = 1;
    for (long i = 0; i < np && rc == GV_OK; i++) {
        double x = x0 + (x1 - x0) * (double)i / (double)(np - 1);
        m.x = x;
        m.A = x / f;
        haff_cycle_opts o = J->a.o;
        o.warm = warm;
        o.nwarm = nwarm;
        haff_cycle_result r;
        rc = haff_cycle_solve(&m, &o, warm ? NULL : (J->have_steady ? &J->steady : NULL), &r);
        if (rc == GV_ECONV && r.periods > 0) rc = GV_OK;
        if (rc) {
            haff_cycle_result_free(&r);
            break;
        }
        all &= r.converged;
        double v[NQUANT];
        cycle_values(&r, v);
        printf("%10.4g %10.4g %10.5g %10.5g %10.4g %10.5g %7d%s %9.3f\n", x, m.A, v[Q_YEXP],
               v[Q_BEDT], v[Q_PPHI], v[Q_PTI], r.periods, r.converged ? " " : "*", r.seconds);
        if (af) {
            FILE *fo = gv_afile_stream(af);
            fprintf(fo, "%.10g,%.10g,%.10g", x, m.A, f);
            for (int q = 0; q < NQUANT; q++)
                if (q != Q_LTI && q != Q_PT) num(fo, v[q]);
            fprintf(fo, ",%d,%d,%.4f\n", r.periods, r.converged, r.seconds);
        }
        free(warm);
        warm = r.state;
        nwarm = r.nstate;
        r.state = NULL;
        haff_cycle_result_free(&r);
    }
    free(warm);
    printf("%ld points in %.3g s (* not periodic to --tol)\n", np, gv_now() - t0);
    if (af) {
        if (rc)
            gv_afile_abort(af);
        else
            rc = gv_afile_commit(af);
    }
    return rc ? rc : all ? GV_OK : 3;
}

static void job_free(cycle_job *J)
{
    if (J->have_steady || J->steady.y) haff_result_free(&J->steady);
    if (J->have_same || J->same.y) haff_result_free(&J->same);
    haff_cycle_result_free(&J->cy);
    for (int f = 0; f < 2; f++) {
        gv_mdrun_free(&J->md[f]);
        gv_mdrun_free(&J->mdi[f]);
    }
    if (J->have_phase) gv_mdphase_free(&J->ph);
    gv_scene_free(J->sc);
}

int haff_cycle_main(int argc, char **argv)
{
    cycle_job J;
    memset(&J, 0, sizeof J);
    int help = 0, rc;
    char *text = NULL;
    cJSON *json = NULL;
    if (!(J.sc = haff_scene_alloc())) return GV_FAIL(GV_ENOMEM, "out of memory");
    if ((rc = haff_cycle_parse(argc, argv, &J, &help)) || help) {
        if (help) help_text();
        goto out;
    }
    if ((rc = cycle_setup(&J))) goto out;
    if (J.a.points) {
        rc = haff_solve(&J.rq, &J.steady);
        J.have_steady = rc == GV_OK;
        rc = cycle_sweep(&J, argc, argv);
        goto out;
    }
    if ((rc = cycle_compute(&J))) goto out;
    gv_provenance pv = {"haff cycle", argc, argv, J.sc, GV_USE_HAFF};
    if (!(json = build_json(&J, &pv)) || !(text = gv_json_print(json))) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory writing JSON");
        goto out;
    }
    if (J.a.out && (rc = write_outputs(&J, &pv, text))) goto out;
    if (J.a.json) {
        printf("%s\n", text);
    } else {
        print_table(&J);
        if (J.have_phase) {
            haff_phase_cmp pc = {&J.ph, &J.cy, J.md[0].y_cm_rest.mean};
            haff_phase_print(stdout, &pc);
        }
    }
    if (!J.cy.converged) rc = 3;
out:
    free(text);
    cJSON_Delete(json);
    job_free(&J);
    return rc;
}
