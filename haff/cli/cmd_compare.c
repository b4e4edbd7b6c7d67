/* cmd_compare.c: `haff compare --md DIR...`: every closure against md runs, like for like
 * (what is compared and how: analysis/compare.c). Parse the options, read every run before
 * anything is solved (a malformed md output is refused, exit 2, before any work), solve each
 * closure on each run (with --uncertainty its variants), then print the table or the JSON and
 * write the CSV and the figure. The closures and their order come from the registry.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "bed.h"
#include "cmd_compare.h"
#include "commands.h"
#include "compare.h"
#include "cycle_phase.h"
#include "compare_plot.h"
#include "gv_error.h"
#include "gv_opt.h"
#include "gv_keys.h"
#include "gv_mdrun.h"
#include "gv_output.h"
#include "gv_util.h"
#include "haff_solve.h"
#include "uncertainty.h"


#define MAX_CLOSURES HAFF_MAX_CLOSURES

/* Compare's closures in its order: those with Haff's constants (fitted to md) first, then
 * those with nothing fitted, each in the registry's order. Returns their number. */
static int compare_closures(const haff_closure **cl)
{
    int n = 0;
    for (int fitted = 1; fitted >= 0; fitted--)
        for (size_t i = 0; i < haff_closure_count(); i++)
            if (haff_closure_has_constants(haff_closure_at(i)) == fitted)
                cl[n++] = haff_closure_at(i);
    return n;
}

/* Compare's closures as "qi<sep>haff<last>kinetic" into buf. */
static const char *closure_list(char *buf, size_t len, const char *sep, const char *last)
{
    const haff_closure *cl[MAX_CLOSURES];
    int n = compare_closures(cl);
    size_t k = 0;
    buf[0] = '\0';
    for (int c = 0; c < n && k < len; c++)
        k += (size_t)snprintf(buf + k, len - k, "%s%s", c == 0 ? "" : c + 1 < n ? sep : last,
                              cl[c]->name);
    return buf;
}


/* ",v", or "," alone when v is not finite (CSV fields never hold nan). */
static void csv_num(FILE *f, double v)
{
    fputc(',', f);
    if (isfinite(v)) fprintf(f, "%.10g", v);
}

/* --closure LIST into o->closures. */
static int parse_closures(haff_compare_args *o, const char *v)
{
    if (strlen(v) >= sizeof o->clos_buf) return GV_FAIL(GV_EINVAL, "--closure '%s': too long", v);
    snprintf(o->clos_buf, sizeof o->clos_buf, "%s", v);
    o->nclos = 0;
    for (char *tok = strtok(o->clos_buf, ","); tok; tok = strtok(NULL, ",")) {
        if (!haff_closure_find(tok) && strcmp(tok, HAFF_CYCLE_COLUMN)) {
            char all[256];
            return GV_FAIL(GV_EINVAL, "--closure '%s': expected %s or %s", tok,
                           closure_list(all, sizeof all, ", ", ", "), HAFF_CYCLE_COLUMN);
        }
        for (int k = 0; k < o->nclos; k++)
            if (!strcmp(o->closures[k], tok)) return GV_FAIL(GV_EINVAL, "--closure: '%s' twice", tok);
        if (o->nclos == MAX_CLOSURES) return GV_FAIL(GV_EINVAL, "--closure: at most %d", MAX_CLOSURES);
        o->closures[o->nclos++] = tok;
    }
    return o->nclos ? GV_OK : GV_FAIL(GV_EINVAL, "--closure: empty list");
}

/* --md DIR, --scene FILE, --set k=v: one more of each (the lists have room for argc). */
static int compare_list(void *dest, const char *name, const char *v)
{
    haff_compare_args *o = dest;
    if (!strcmp(name, "--md"))
        o->mdpaths[o->nmd++] = (char *)v;
    else if (!strcmp(name, "--scene"))
        o->scenes[o->nscenes++] = (char *)v;
    else
        o->sets[o->nsets++] = (char *)v;
    return GV_OK;
}

static int compare_closure(void *dest, const char *name, const char *v)
{
    (void)name;
    return parse_closures(dest, v);
}

/* --frame lab|plate. */
static int compare_frame(void *dest, const char *name, const char *v)
{
    (void)name;
    haff_compare_args *o = dest;
    o->frame = v;
    if (strcmp(v, "lab") && strcmp(v, "plate"))
        return GV_FAIL(GV_EINVAL, "--frame '%s': expected lab or plate", v);
    return GV_OK;
}

/* --temperature pooled|snapshot|internal. */
static int compare_temperature(void *dest, const char *name, const char *v)
{
    (void)name;
    haff_compare_args *o = dest;
    o->temperature = v;
    if (strcmp(v, "pooled") && strcmp(v, "snapshot") && strcmp(v, "internal"))
        return GV_FAIL(GV_EINVAL, "--temperature '%s': expected pooled, snapshot or internal",
                       v);
    return GV_OK;
}

#define COMPARE_NOPT 12
/* haff compare's options, into o (the parser's and the help's one table); clhelp: the help
 * line of --closure. */
static void compare_opt_table(haff_compare_args *o, gv_opt opts[COMPARE_NOPT], const char *clhelp)
{
    const gv_opt t[COMPARE_NOPT] = {
        {"--md", NULL, GV_OPT_CALL, o, 0, 0, 0, compare_list, "DIR",
         "an md run, or a directory of runs (repeatable)"},
        {"--closure", NULL, GV_OPT_CALL, o, 0, 0, 0, compare_closure, "LIST", clhelp},
        {"--frame", NULL, GV_OPT_CALL, o, 0, 0, 0, compare_frame, "lab|plate",
         "md's lab frame (default) or plate frame"},
        {"--temperature", NULL, GV_OPT_CALL, o, 0, 0, 0, compare_temperature, "T",
         "md's T: pooled (default), snapshot or internal"},
        {"--scene", NULL, GV_OPT_CALL, o, 0, 0, 0, compare_list, "FILE",
         "a scene fragment over every run's scene (repeatable, in order)"},
        {"--set", NULL, GV_OPT_CALL, o, 0, 0, 0, compare_list, "key=value",
         "a scene key over every run's scene (repeatable)"},
        {"--uncalibrated", NULL, GV_OPT_FLAG, &o->uncalibrated, 0, 0, 0, NULL, NULL,
         "qi and haff with the scene's constants, not the shipped calibration"},
        {"--uncertainty", NULL, GV_OPT_FLAG, &o->uncertainty, 0, 0, 0, NULL, NULL,
         "also the spread of phi_cell0, T_cell0, y_exp over each closure's variants, each "
         "solved with one setting changed (kinetic: wall_rate=contact, spring_loss=off, "
         "wall=contact, phi_rest=0.815 and 0.852; qi, haff: the phi_rest pair and D=2); '!' "
         "marks a closure with a variant that found no solution"},
        {"--phase", NULL, GV_OPT_FLAG, &o->phase, 0, 0, 0, NULL, NULL,
         "with cycle among the closures: also each run phase bin by phase bin against md's "
         "phase.csv (the bottom cell's phi, vy, T, T_internal and y_cm, both frames, rms over "
         "the bins; JSON: runs[].phase)"},
        {"--json", NULL, GV_OPT_FLAG, &o->json, 0, 0, 0, NULL, NULL,
         "one JSON object on stdout: {\"runs\": [{\"name\", \"source\" (md or lammps), \"x\", \"md\": {\"phi_cell0\", "
         "\"T_cell0\", \"y_exp\"} as {mean, sem}, \"closures\": {NAME: {\"phi_cell0\", "
         "\"T_cell0\", \"y_exp\", \"profile_distance\", \"bulk_cells\", \"valid\", "
         "\"converged\", \"constants\", \"variants_spread\"} or {\"error\"}}}]}"},
        {"-o", NULL, GV_OPT_TEXT, &o->out_path, 0, 0, 0, NULL, "FILE",
         "the table as CSV (provenance header), one row per run and closure"},
        {"--plot", NULL, GV_OPT_TEXT, &o->plot_path, 0, 0, 0, NULL, "FILE",
         "md's phi(y) and T(y) with error bars against every closure, the height where the "
         "kinetic Knudsen number reaches 1 marked (gnuplot; several runs: FILE for the first, "
         "FILE-NAME.png for the others)"},
    };
    memcpy(opts, t, sizeof t);
}

/* haff compare --help: the text, and the option lines from compare_opt_table. */
static void usage(FILE *out)
{
    char all[256];
    closure_list(all, sizeof all, ",", ",");
    fprintf(out,
            "usage: haff compare --md DIR [--md DIR ...] [--closure %s]\n"
            "                    [--frame lab|plate] [--temperature pooled|snapshot|internal]\n"
            "                    [--scene FILE ...] [--set key=value ...] [--uncalibrated]\n"
            "                    [--uncertainty] [--json] [-o FILE.csv] [--plot FILE.png]\n"
            "\n"
            "Every closure against md runs, like for like. DIR is an md run directory (with\n"
            "fields.csv and summary.json), a LAMMPS run of md's protocol (`md lammps SCENE\n"
            "-o DIR --run`: DIR/lammps.json; a row marked [lammps], lab frame and pooled T\n"
            "only), or a directory holding runs one or two levels\n"
            "down (`haff compare --md data/md/runs` compares all of data/md). Each run's\n"
            "recorded scene (the keys it set, from fields.csv) is solved with each closure,\n"
            "and the theory is averaged over md's own cells:\n"
            "  phi_cell0  area fraction of md's bottom cell [0, cell_h) against the theory's\n"
            "             mean over the same interval (qi, haff: phi_rest rho / rho_rest);\n"
            "  T_cell0    md's T there (--temperature: pooled, the default; snapshot;\n"
            "             internal, the cell's mean velocity removed per phase of the cycle)\n"
            "             against the theory's mass-weighted mean over the cell;\n"
            "  y_exp      md's y_cm vibrated - at rest against the closure's y_exp;\n"
            "  dist       rms of T_theory / T_md - 1 over md's bulk cells (area fraction >=\n"
            "             1/10 of its largest, bottom cell excluded), with the number of cells.\n"
            "qi and haff take Haff's constants from the shipped calibration (haff fit on\n"
            "data/md: data/haff/calibration_qi.scene, calibration_haff.scene, embedded);\n"
            "--uncalibrated leaves them at the scene's values (1: T not in md's units, marked\n"
            "u). Then every --scene FILE in order (the later wins key by key; e.g. a fragment\n"
            "`haff fit --save` writes) and the --set values apply to every run's scene (e.g.\n"
            "--set wall=contact). --frame lab (default) reads md's cells in the lab frame\n"
            "(fields.csv: y from the plate's mean position), plate its plate frame\n"
            "(fields_plate.csv: y from the plate's position at each sample); the theory's\n"
            "y is from its wall in both.\n"
            "\n",
            all);
    char clhelp[512];
    snprintf(clhelp, sizeof clhelp,
             "comma-separated closures (default %s), and %s: the kinetic closure's "
             "time-dependent model (haff cycle), cycle-averaged on md's cells in the frame "
             "and T asked for (a few s a run)",
             all, HAFF_CYCLE_COLUMN);
    haff_compare_args o;
    gv_opt opts[COMPARE_NOPT];
    compare_opt_table(&o, opts, clhelp);
    gv_opt_help(out, opts, COMPARE_NOPT);
    fprintf(out,
            "\n"
            "Exit status: 0; 2 for bad input (an unreadable or malformed md output is named with\n"
            "its file and line, before anything is solved: also values outside their physical\n"
            "range, a fields.csv without its '# param' lines or of the other frame, and a\n"
            "summary.json of another run); 1 otherwise. A closure that finds\n"
            "no solution for a run is reported in its row, not as a failure of the command.\n");
}

/* The index of the cycle column in o->closures, or -1. */
static int cycle_index(const haff_compare_args *o)
{
    for (int c = 0; c < o->nclos; c++)
        if (!strcmp(o->closures[c], HAFF_CYCLE_COLUMN)) return c;
    return -1;
}

/* See cmd_compare.h. */
int haff_compare_parse(int argc, char **argv, haff_compare_args *o, int *help)
{
    memset(o, 0, sizeof *o);
    *help = 0;
    o->frame = "lab";
    o->temperature = "pooled";
    const haff_closure *all[MAX_CLOSURES];
    o->nclos = compare_closures(all);
    for (int c = 0; c < o->nclos; c++) o->closures[c] = all[c]->name;
    o->mdpaths = calloc((size_t)argc, sizeof *o->mdpaths);
    o->sets = calloc((size_t)argc, sizeof *o->sets);
    o->scenes = calloc((size_t)argc, sizeof *o->scenes);
    if (!o->mdpaths || !o->sets || !o->scenes) return GV_FAIL(GV_ENOMEM, "out of memory");
    gv_opt opts[COMPARE_NOPT];
    compare_opt_table(o, opts, NULL);
    int rc = gv_opt_parse(argc, argv, 2, opts, COMPARE_NOPT, "haff compare", NULL, NULL, help);
    if (rc || *help) return rc;
    if (o->nmd == 0) return GV_FAIL(GV_EINVAL, "haff compare needs --md DIR (see haff compare --help)");
    if (o->phase && cycle_index(o) < 0)
        return GV_FAIL(GV_EINVAL, "--phase needs %s among the closures (--closure ...,%s)",
                       HAFF_CYCLE_COLUMN, HAFF_CYCLE_COLUMN);
    for (int c = 0; c < o->nclos; c++)
        if (!strcmp(o->closures[c], HAFF_CYCLE_COLUMN) &&
            (o->plot_path || !strcmp(o->temperature, "snapshot")))
            return GV_FAIL(GV_EINVAL, "--closure %s: not with --plot or --temperature snapshot "
                                      "(the cycle has no per-snapshot T and no profile to draw)",
                           HAFF_CYCLE_COLUMN);
    rc = o->out_path ? gv_check_output_path(o->out_path, "-o") : GV_OK;
    if (rc) return rc;
    return o->plot_path ? haff_compare_plot_check(o->plot_path) : GV_OK;
}

void haff_compare_args_free(haff_compare_args *a)
{
    free(a->mdpaths);
    free(a->sets);
    free(a->scenes);
    a->mdpaths = a->sets = a->scenes = NULL;
}

/* Append text to the malloc'd *buf (NULL: empty). */
static int append_text(char **buf, const char *text)
{
    size_t a = *buf ? strlen(*buf) : 0, b = strlen(text);
    char *n = realloc(*buf, a + b + 2);
    if (!n) return GV_FAIL(GV_ENOMEM, "out of memory");
    memcpy(n + a, text, b);
    n[a + b] = '\n';
    n[a + b + 1] = '\0';
    *buf = n;
    return GV_OK;
}

/* The scene layers of every closure: its calibration (unless --uncalibrated), then the
 * --scene files in order (the later wins key by key), as one text per closure in frags[c].
 * Each file and the --set values are first checked on a scratch scene, so that a bad one is
 * named with its own file and line before any work. */
static int compare_frags(const haff_compare_args *o, char **frags)
{
    char *user = NULL;
    gv_scene *probe = haff_scene_alloc();
    int rc = probe ? GV_OK : GV_ENOMEM;
    for (int i = 0; !rc && i < o->nscenes; i++) {
        char *text = NULL;
        rc = gv_read_file(o->scenes[i], "scene file ", (size_t)1 << 20, 1, &text, NULL);
        if (!rc) rc = gv_scene_load_text(probe, text, gv_esc(o->scenes[i]));
        if (!rc) rc = append_text(&user, text);
        free(text);
    }
    for (int i = 0; !rc && i < o->nsets; i++) rc = gv_scene_set_kv(probe, o->sets[i], "--set");
    gv_scene_free(probe);
    for (int c = 0; !rc && c < o->nclos; c++) {
        const char *origin, *cal = o->uncalibrated ? NULL : haff_calibration(o->closures[c], &origin);
        if (cal) rc = append_text(&frags[c], cal);
        if (!rc && user) rc = append_text(&frags[c], user);
    }
    free(user);
    return rc;
}

/* The origin of closure c's scene layers, for messages and provenance. */
static const char *frag_origin(const haff_compare_args *o, int c)
{
    const char *origin;
    int cal = !o->uncalibrated && haff_calibration(o->closures[c], &origin);
    if (cal) return o->nscenes ? "the calibration and the --scene files" : origin;
    return "the --scene files";
}

/* --uncertainty: the spread of phi_cell0, T_cell0 and y_exp over the closure's variants
 * (haff_variant_list), each solved with its setting after the --set values, as th->lo/hi
 * (theory/nominal - 1; 0 included). A variant without a solution is counted in th->nvar_failed. */
static int compare_band(const haff_compare_args *o, const gv_mdrun *R, int c, const char *frag,
                        const char *origin, haff_theory *th)
{
    int nv;
    const char *const *vl = haff_variant_list(o->closures[c], &nv);
    char **sets = malloc((size_t)(o->nsets + 1) * sizeof *sets);
    if (!sets) return GV_FAIL(GV_ENOMEM, "out of memory");
    memcpy(sets, o->sets, (size_t)o->nsets * sizeof *sets);
    double nom[3] = {th->rho0, th->T0, th->y_exp};
    for (int q = 0; q < 3; q++) th->lo[q] = th->hi[q] = isfinite(nom[q]) ? 0 : NAN;
    for (int k = 0; k < nv; k++) {
        haff_theory v;
        sets[o->nsets] = (char *)vl[k];
        haff_compare_solve(R, o->closures[c], frag, origin, sets, o->nsets + 1, &v);
        double val[3] = {v.rho0, v.T0, v.y_exp};
        th->nvar_failed += !v.ok;
        for (int q = 0; v.ok && q < 3; q++) {
            double rel = val[q] / nom[q] - 1;
            if (!isfinite(rel)) continue;
            th->lo[q] = fmin(th->lo[q], rel);
            th->hi[q] = fmax(th->hi[q], rel);
        }
    }
    free(sets);
    return GV_OK;
}

/* The table as CSV with the provenance header. */
static int compare_csv(const haff_compare_args *o, int argc, char **argv, const gv_mdrun *runs,
                       size_t nruns, const haff_theory *th)
{
    gv_afile *af = gv_afile_open(o->out_path);
    if (!af) return GV_EIO;
    FILE *f = gv_afile_stream(af);
    gv_provenance pv = {"haff compare", argc, argv, NULL, 0};
    gv_provenance_write_csv(f, &pv);
    fprintf(f, "# md cells in the %s frame, md temperature %s; cell0 = md's bottom cell "
               "[0, cell_h): phi its area fraction, T its mass-weighted temperature, the theory "
               "averaged over the same cell; y from the plate's mean position (the theory's "
               "from its wall)\n",
            o->frame, o->temperature);
    fprintf(f, "# *_var_lo, *_var_hi: with --uncertainty, the spread (theory/nominal - 1) over "
               "the closure's variants (haff compare --help)\n");
    fprintf(f, "# constants: none (kinetic, nothing fitted), calibrated (qi, haff: haff fit on "
               "data/md), uncalibrated (Haff's constants at 1: T not in physical units)\n");
    for (size_t r = 0; r < nruns; r++) /* the rows of LAMMPS runs (md lammps), named */
        if (!strcmp(runs[r].source, "lammps")) {
            fputs("# a LAMMPS run of md's protocol (md lammps), not md: ", f);
            gv_fputs_escaped(runs[r].dir, f);
            fputc('\n', f);
        }
    fprintf(f, "run,closure,N,W,f,x,md_phi_cell0,md_phi_cell0_sem,phi_cell0,md_T_cell0,md_T_cell0_sem,"
               "T_cell0,md_y_exp,md_y_exp_sem,y_exp,profile_distance,bulk_cells,valid,converged,"
               "constants,phi_cell0_var_lo,phi_cell0_var_hi,T_cell0_var_lo,T_cell0_var_hi,"
               "y_exp_var_lo,y_exp_var_hi,error\n");
    for (size_t r = 0; r < nruns; r++)
        for (int c = 0; c < o->nclos; c++) {
            const gv_mdrun *R = &runs[r];
            const haff_theory *t = &th[r * (size_t)o->nclos + (size_t)c];
            gv_fputs_escaped(R->dir, f);
            fprintf(f, ",%s", o->closures[c]);
            for (int k = 0; k < 3; k++) csv_num(f, haff_mdrun_key(R, (const char *[]){"N", "W", "f"}[k]));
            double v[11] = {R->x,        R->rho0.mean,  R->rho0.sem, t->rho0,
                            R->T0.mean,  R->T0.sem,     t->T0,       R->y_exp.mean,
                            R->y_exp.sem, t->y_exp,     t->dist};
            for (int k = 0; k < 11; k++) csv_num(f, v[k]);
            fprintf(f, ",%d,%d,%d,%s", t->ncells, t->valid, t->converged,
                    !t->ok ? "" : t->constants);
            for (int q = 0; q < 3; q++) csv_num(f, t->lo[q]), csv_num(f, t->hi[q]);
            fputc(',', f);
            /* the message without commas and quotes, so the row stays one CSV row */
            for (const char *e = t->ok ? "" : t->err; *e; e++)
                fputc(*e == ',' || *e == '"' || (unsigned char)*e < 0x20 ? ';' : *e, f);
            fputc('\n', f);
        }
    if (ferror(f)) {
        gv_afile_abort(af);
        return GV_FAIL(GV_EIO, "error writing %s", o->out_path);
    }
    return gv_afile_commit(af);
}

/* One closure's entry of the JSON. */
static cJSON *theory_json(const haff_theory *t)
{
    cJSON *ce = cJSON_CreateObject();
    if (!ce) return NULL;
    if (!t->ok) {
        cJSON_AddStringToObject(ce, "error", t->err);
        return ce;
    }
    haff_json_num_or_null(ce, "phi_cell0", t->rho0);
    haff_json_num_or_null(ce, "T_cell0", t->T0);
    haff_json_num_or_null(ce, "y_exp", t->y_exp);
    haff_json_num_or_null(ce, "profile_distance", t->dist);
    cJSON_AddNumberToObject(ce, "bulk_cells", t->ncells);
    cJSON_AddBoolToObject(ce, "valid", t->valid);
    cJSON_AddBoolToObject(ce, "converged", t->converged);
    cJSON_AddStringToObject(ce, "constants", t->constants);
    if (!isfinite(t->lo[2])) return ce;
    cJSON *b = cJSON_AddObjectToObject(ce, "variants_spread");
    static const char *q[3] = {"phi_cell0", "T_cell0", "y_exp"};
    for (int k = 0; b && k < 3; k++) {
        cJSON *r = cJSON_AddObjectToObject(b, q[k]);
        if (!r) break;
        haff_json_num_or_null(r, "rel_lo", t->lo[k]);
        haff_json_num_or_null(r, "rel_hi", t->hi[k]);
    }
    cJSON_AddNumberToObject(ce, "variants_failed", t->nvar_failed);
    return ce;
}

/* The comparison as one JSON object on stdout. */
/* --phase: a run's md phase tables and the cycle column's solve on as many bins, kept for the
 * column and the phase comparison (one solve for both). */
typedef struct {
    gv_mdphase ph;
    haff_cycle_result cy;
    int ok;
    char err[300];
} run_phase;

/* Read R's phase tables (bad input: the error, exit 2) and solve the cycle on them (a run
 * without a solution keeps its message in p->err, and the command goes on). */
static int phase_solve(const haff_compare_args *o, const gv_mdrun *R, char *const *frags,
                       run_phase *p)
{
    int c = cycle_index(o);
    memset(p, 0, sizeof *p);
    int rc = gv_mdrun_phase(R->dir, &p->ph);
    if (rc) return rc;
    p->ok = haff_compare_cycle_run(R, frags[c], frag_origin(o, c), o->sets, o->nsets,
                                   (int)p->ph.nbin, &p->cy) == GV_OK;
    if (!p->ok) snprintf(p->err, sizeof p->err, "%s", gv_errmsg());
    return GV_OK;
}

static void phase_free(run_phase *p)
{
    haff_cycle_result_free(&p->cy);
    gv_mdphase_free(&p->ph);
}

/* Run R against md's phase.csv, printed (json NULL) or as json.phase. */
static void compare_phase(const gv_mdrun *R, const run_phase *p, cJSON *json)
{
    haff_phase_cmp pc = {&p->ph, &p->cy, R->y_cm_rest.mean};
    if (p->ok && json) {
        haff_phase_json(json, &pc);
    } else if (p->ok) {
        printf("\n%s, phase by phase (%s):", gv_esc(R->name),
               p->cy.converged ? "periodic" : "NOT periodic to tol");
        haff_phase_print(stdout, &pc);
    } else if (json) {
        cJSON *e = cJSON_AddObjectToObject(json, "phase");
        if (e) cJSON_AddStringToObject(e, "error", p->err);
    } else {
        printf("\n%s, phase by phase: %s\n", gv_esc(R->name), gv_esc(p->err));
    }
}

static int compare_json(const haff_compare_args *o, const gv_mdrun *runs, size_t nruns,
                        const haff_theory *th, const run_phase *P)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "frame", o->frame);
    cJSON_AddStringToObject(root, "temperature", o->temperature);
    cJSON_AddStringToObject(root, "cell0", "md's bottom cell [0, cell_h): area fraction phi, "
                                           "mass-weighted T; the theory averaged over it");
    cJSON *arr = cJSON_AddArrayToObject(root, "runs");
    for (size_t r = 0; root && arr && r < nruns; r++) {
        const gv_mdrun *R = &runs[r];
        cJSON *e = cJSON_CreateObject(), *md = cJSON_CreateObject(), *cl = cJSON_CreateObject();
        if (!e || !md || !cl) {
            cJSON_Delete(e), cJSON_Delete(md), cJSON_Delete(cl);
            break;
        }
        cJSON_AddStringToObject(e, "name", R->name);
        cJSON_AddStringToObject(e, "dir", R->dir);
        cJSON_AddStringToObject(e, "source", R->source);
        cJSON_AddNumberToObject(e, "x", R->x);
        gv_json_add_mean_sem(md, "phi_cell0", R->rho0.mean, R->rho0.sem);
        gv_json_add_mean_sem(md, "T_cell0", R->T0.mean, R->T0.sem);
        gv_json_add_mean_sem(md, "y_exp", R->y_exp.mean, R->y_exp.sem);
        cJSON_AddItemToObject(e, "md", md);
        for (int c = 0; c < o->nclos; c++)
            cJSON_AddItemToObject(cl, o->closures[c], theory_json(&th[r * (size_t)o->nclos + (size_t)c]));
        cJSON_AddItemToObject(e, "closures", cl);
        cJSON_AddItemToArray(arr, e);
        if (P) compare_phase(R, &P[r], e);
    }
    char *text = root ? gv_json_print(root) : NULL;
    cJSON_Delete(root);
    if (!text) return GV_FAIL(GV_ENOMEM, "out of memory writing JSON");
    printf("%s\n", text);
    free(text);
    return GV_OK;
}

/* The band row under quantity k's row of one run: each closure's spread over its variants
 * (th: the run's closures). */
static void band_row_q(const haff_compare_args *o, const haff_theory *th, int k)
{
    printf("%-18s %6s %-9s %-22s", "", "", "", "  variants");
    for (int c = 0; c < o->nclos; c++) {
        char b[64];
        if (isfinite(th[c].lo[k]))
            snprintf(b, sizeof b, "%+.0f..%+.0f%%%s", 100 * th[c].lo[k], 100 * th[c].hi[k],
                     th[c].nvar_failed ? "!" : "");
        else
            snprintf(b, sizeof b, "-");
        printf(" %14s", b);
    }
    printf("\n");
}

/* The readable table on stdout. */
static void compare_table(const haff_compare_args *o, const gv_mdrun *runs, size_t nruns,
                          const haff_theory *th)
{
    printf("haff compare: %zu md run%s, closures", nruns, nruns == 1 ? "" : "s");
    for (int c = 0; c < o->nclos; c++) printf(" %s", o->closures[c]);
    printf("; md cells in the %s frame, md T %s\n", o->frame, o->temperature);
    printf("%-18s %6s %-9s %-22s", "run", "x", "", "md (+- sem)");
    for (int c = 0; c < o->nclos; c++) printf(" %14s", o->closures[c]);
    printf("\n");
    int any_u = 0;
    for (size_t r = 0; r < nruns; r++) {
        const gv_mdrun *R = &runs[r];
        const char *q[4] = {"phi_cell0", "T_cell0", "y_exp", "dist"};
        char name[64];
        gv_escape(R->name, name, sizeof name);
        if (!strcmp(R->source, "lammps")) /* a LAMMPS run of md's protocol (md lammps) */
            snprintf(name + (strlen(name) > 54 ? 54 : strlen(name)), 10, " [lammps]");
        for (int k = 0; k < 4; k++) {
            char mdv[64] = "", xs[32] = "";
            gv_ms v = k == 0 ? R->rho0 : k == 1 ? R->T0 : R->y_exp;
            if (k < 3) haff_fmt_ms(mdv, sizeof mdv, v);
            if (k == 0) snprintf(xs, sizeof xs, "%.3g", R->x);
            printf("%-18s %6s %-9s %-22s", k == 0 ? name : "", xs, q[k], mdv);
            for (int c = 0; c < o->nclos; c++) {
                const haff_theory *t = &th[r * (size_t)o->nclos + (size_t)c];
                double tv = k == 0 ? t->rho0 : k == 1 ? t->T0 : k == 2 ? t->y_exp : t->dist;
                int u = t->ok && !strcmp(t->constants, "uncalibrated");
                any_u |= u;
                if (!t->ok)
                    printf(" %14s", k == 0 ? "(no solution)" : "");
                else if (!isfinite(tv))
                    printf(" %14s", "-");
                else if (k == 3)
                    printf(" %9.3g (%2d)", tv, t->ncells);
                else
                    printf(" %12.4g%s%s", tv, u ? "u" : " ", t->valid ? " " : "*");
            }
            printf("\n");
            if (o->uncertainty && k < 3) band_row_q(o, &th[r * (size_t)o->nclos], k);
        }
    }
    printf("(cell0: md's bottom cell [0, cell_h), the theory averaged over it; * the closure's "
           "validity check fails;%s dist: rms of T_theory/T_md - 1 over the bulk cells, their "
           "number in parentheses%s)\n",
           any_u ? " u uncalibrated: Haff's constants at 1, T not in physical units;" : "",
           o->uncertainty ? "; variants: the spread over the closure's variants (--help), ! one "
                            "found no solution"
                          : "");
    for (size_t r = 0; r < nruns; r++)
        for (int c = 0; c < o->nclos; c++) {
            const haff_theory *t = &th[r * (size_t)o->nclos + (size_t)c];
            if (!t->ok) printf("  %s, %s: %s\n", gv_esc(runs[r].name), o->closures[c], gv_esc(t->err));
        }
    if (o->out_path) printf("  wrote %s\n", gv_esc(o->out_path));
}

/* See commands.h. */
int haff_compare_main(int argc, char **argv)
{
    haff_compare_args o;
    char *frags[MAX_CLOSURES] = {NULL};
    gv_mdrun *runs = NULL;
    size_t nruns = 0;
    haff_theory *th = NULL;
    run_phase *P = NULL; /* --phase: one per run */
    int help = 0, rc;
    if ((rc = haff_compare_parse(argc, argv, &o, &help)) || help) {
        if (help) usage(stdout);
        goto out;
    }
    if ((rc = compare_frags(&o, frags))) goto out;
    /* read every run before solving anything */
    if ((rc = haff_read_mdruns_view(o.mdpaths, o.nmd, o.frame, o.temperature, &runs, &nruns)))
        goto out;
    if (!(th = calloc(nruns * (size_t)o.nclos, sizeof *th))) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory");
        goto out;
    }
    if (o.phase && !(P = calloc(nruns, sizeof *P))) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory");
        goto out;
    }
    for (size_t r = 0; r < nruns; r++)
        for (int c = 0; c < o.nclos; c++) {
            haff_theory *t = &th[r * (size_t)o.nclos + (size_t)c];
            if (P && c == cycle_index(&o)) { /* the column from the phase comparison's solve */
                if ((rc = phase_solve(&o, &runs[r], frags, &P[r]))) goto out;
                if (P[r].ok) {
                    haff_compare_cycle_theory(&runs[r], &P[r].cy, t);
                } else {
                    memset(t, 0, sizeof *t);
                    t->rho0 = t->T0 = t->y_exp = t->dist = NAN;
                    snprintf(t->err, sizeof t->err, "%s", P[r].err);
                }
            } else {
                haff_compare_solve(&runs[r], o.closures[c], frags[c], frag_origin(&o, c),
                                   o.sets, o.nsets, t);
            }
            for (int q = 0; q < 3; q++) t->lo[q] = t->hi[q] = NAN;
            if (o.uncertainty && t->ok &&
                (rc = compare_band(&o, &runs[r], c, frags[c], frag_origin(&o, c), t)))
                goto out;
        }
    if (o.out_path && (rc = compare_csv(&o, argc, argv, runs, nruns, th))) goto out;
    if (o.plot_path) {
        const char *origins[MAX_CLOSURES];
        for (int c = 0; c < o.nclos; c++) origins[c] = frag_origin(&o, c);
        if ((rc = haff_compare_plot_layers(o.plot_path, runs, nruns, o.closures, o.nclos,
                                           (const char *const *)frags, origins, o.sets,
                                           o.nsets)))
            goto out;
    }
    if (o.json) {
        rc = compare_json(&o, runs, nruns, th, P);
    } else {
        compare_table(&o, runs, nruns, th);
        for (size_t r = 0; P && r < nruns; r++) compare_phase(&runs[r], &P[r], NULL);
    }
out:
    for (size_t r = 0; P && r < nruns; r++) phase_free(&P[r]);
    free(P);
    for (size_t r = 0; r < nruns; r++) gv_mdrun_free(&runs[r]);
    for (int c = 0; c < MAX_CLOSURES; c++) free(frags[c]);
    free(runs);
    free(th);
    haff_compare_args_free(&o);
    return rc;
}
