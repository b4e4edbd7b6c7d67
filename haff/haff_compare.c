/* haff_compare.c: `haff compare --md DIR...`: every closure against md runs, like for like.
 *
 * For each md run (DIR/fields.csv and DIR/summary.json, read by common/gv_mdrun.c) the scene
 * the run recorded (the keys it set) is solved with each closure asked for, and the theory is
 * averaged over md's own cells:
 *   - rho0: the area fraction of md's bottom cell [y_lo, y_hi) against the theory's mean area
 *     fraction over the same interval of its profile (y from the theory's wall, as md's y from
 *     the plate's mean position). qi and haff have a density in units of the rest density
 *     rho_rest; their area fraction is phi_rest rho / rho_rest (the rest pile's packing,
 *     `phi_rest`, is where rho = rho_rest);
 *   - T0: md's T of that cell (pooled by default; --temperature snapshot or internal, the
 *     latter with the cell's mean velocity removed per phase of the cycle) against the
 *     theory's mass-weighted mean int phi T dy / int phi dy over it;
 *   - y_exp: md's y_cm vibrated minus at rest against the closure's own y_exp;
 *   - profile distance: the rms of T_theory / T_md - 1 over md's bulk cells (area fraction at
 *     least a tenth of md's largest, the bottom cell excluded, and inside the theory's
 *     profile), T_theory mass-weighted over each cell; with the number of cells used.
 * md's cells are read in the lab frame (y from the plate's mean position) or, with --frame
 * plate, in the plate frame (y from the plate's position at each sample); the theory's y is
 * from its wall in both (the wall's position is the closure's documented choice).
 * qi and haff use the scene's t, r, gamma, a (1 unless set: `haff fit` is what puts them in
 * md's units); kinetic has nothing to fit. Every run is read before anything is solved, so a
 * malformed md output is refused (exit 2) before any work.
 */
#define _POSIX_C_SOURCE 200809L
#include "haff_compare.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "gv_error.h"
#include "gv_keys.h"
#include "gv_mdrun.h"
#include "gv_output.h"
#include "haff_fit.h"
#include "haff_solve.h"

#define MAX_CLOSURES 3


static void usage(FILE *out)
{
    fprintf(out,
            "usage: haff compare --md DIR [--md DIR ...] [--closure qi,haff,kinetic]\n"
            "                    [--frame lab|plate] [--temperature pooled|snapshot|internal]\n"
            "                    [--scene FILE] [--set key=value ...] [--json] [-o FILE]\n"
            "\n"
            "Every closure against md runs, like for like. DIR is an md run directory (with\n"
            "fields.csv and summary.json), or a directory holding runs one or two levels\n"
            "down (`haff compare --md data/md/runs` compares all of data/md). Each run's\n"
            "recorded scene (the keys it set, from fields.csv) is solved with each closure,\n"
            "and the theory is averaged over md's own cells:\n"
            "  rho0   area fraction of md's bottom cell [0, cell_h) against the theory's mean\n"
            "         over the same interval (qi, haff: phi_rest rho / rho_rest);\n"
            "  T0     md's T there (--temperature: pooled, the default; snapshot; internal,\n"
            "         the cell's mean velocity removed per phase of the cycle) against the\n"
            "         theory's mass-weighted mean;\n"
            "  y_exp  md's y_cm vibrated - at rest against the closure's y_exp;\n"
            "  dist   rms of T_theory / T_md - 1 over md's bulk cells (area fraction >= 1/10\n"
            "         of its largest, bottom cell excluded), with the number of cells.\n"
            "qi and haff keep their constants t, r, gamma, a at the scene's values (1 unless\n"
            "set): their T is in md's units only once fitted. --scene FILE (e.g. the fragment\n"
            "`haff fit --save` writes) and then --set apply keys to every run's scene (e.g.\n"
            "--set wall=contact). --frame lab (default) reads md's cells in the lab frame\n"
            "(fields.csv: y from the plate's mean position), plate its plate frame\n"
            "(fields_plate.csv: y from the plate's position at each sample); the theory's\n"
            "y is from its wall in both.\n"
            "\n"
            "  --closure LIST  comma-separated closures (default qi,haff,kinetic)\n"
            "  --json          one JSON object on stdout: {\"runs\": [{\"name\", \"x\", \"md\":\n"
            "                  {\"rho0\", \"T0\", \"y_exp\"} as {mean, sem}, \"closures\": {NAME:\n"
            "                  {\"rho0\", \"T0\", \"y_exp\", \"profile_distance\", \"bulk_cells\",\n"
            "                  \"valid\", \"converged\"} or {\"error\"}}}]}\n"
            "  -o FILE         the table as CSV (provenance header), one row per run and closure\n"
            "\n"
            "Exit status: 0; 2 for bad input (an unreadable or malformed md output is named with\n"
            "its file and line, before anything is solved); 1 otherwise. A closure that finds\n"
            "no solution for a run is reported in its row, not as a failure of the command.\n");
}

/* Trapezoid means over [lo, hi) of phi and of phi T on the profile (y, phi, T; n points);
 * 0 if the profile does not cover the interval. */
static int cell_mean(const double *y, const double *phi, const double *T, size_t n, double lo,
                     double hi, double *phi_mean, double *T_mean)
{
    if (n < 2 || y[0] > lo + 1e-12 * (1 + fabs(lo)) || y[n - 1] < hi) return 0;
    double m = 0, mt = 0;
    for (size_t i = 0; i + 1 < n; i++) {
        double a = y[i] > lo ? y[i] : lo, b = y[i + 1] < hi ? y[i + 1] : hi;
        if (!(b > a)) continue;
        /* linear interpolation of phi and phi T inside [y_i, y_i+1] at a and b */
        double h = y[i + 1] - y[i];
        double wa = (a - y[i]) / h, wb = (b - y[i]) / h;
        double pa = phi[i] + wa * (phi[i + 1] - phi[i]), pb = phi[i] + wb * (phi[i + 1] - phi[i]);
        double qa = phi[i] * T[i] + wa * (phi[i + 1] * T[i + 1] - phi[i] * T[i]);
        double qb = phi[i] * T[i] + wb * (phi[i + 1] * T[i + 1] - phi[i] * T[i]);
        m += 0.5 * (pa + pb) * (b - a);
        mt += 0.5 * (qa + qb) * (b - a);
    }
    if (!(m > 0)) return 0;
    *phi_mean = m / (hi - lo);
    *T_mean = mt / m;
    return 1;
}

/* See haff_compare.h. */
int haff_solve_on_run(const gv_mdrun *run, const char *cname, const char *frag,
                      const char *frag_path, char **sets, int nsets, const char *out_points,
                      haff_result *res, double **phi)
{
    *phi = NULL;
    gv_scene *sc = gv_scene_alloc_all();
    haff_request rq;
    int rc = sc ? GV_OK : GV_ENOMEM;
    if (!rc) rc = gv_mdrun_apply_scene(run, sc);
    if (!rc && frag) rc = gv_scene_load_text(sc, frag, frag_path);
    for (int i = 0; !rc && i < nsets; i++) rc = gv_scene_set_kv(sc, sets[i], "--set");
    if (!rc) rc = gv_scene_set(sc, "closure", cname, "--closure");
    if (!rc) rc = gv_scene_set(sc, "out_points", out_points, "haff compare");
    if (!rc) rc = haff_request_from_scene(sc, &rq);
    if (!rc) rc = haff_solve(&rq, res);
    gv_scene_free(sc);
    if (rc) return rc;
    size_t n = res->n;
    *phi = malloc((n ? n : 1) * sizeof **phi);
    if (!*phi) return GV_FAIL(GV_ENOMEM, "out of memory");
    int has_phi = n > 0 && isfinite(res->phi[0]);
    for (size_t i = 0; i < n; i++)
        (*phi)[i] = has_phi ? res->phi[i] : rq.model.phi_rest * res->rho[i] / rq.model.rho_rest;
    return GV_OK;
}

/* See haff_compare.h. */
void haff_compare_solve(const gv_mdrun *run, const char *cname, const char *frag,
                        const char *frag_path, char **sets, int nsets, haff_theory *th)
{
    memset(th, 0, sizeof *th);
    th->rho0 = th->T0 = th->y_exp = th->dist = NAN;
    haff_result res = {0};
    double *phi = NULL;
    if (haff_solve_on_run(run, cname, frag, frag_path, sets, nsets, "4001", &res, &phi)) {
        snprintf(th->err, sizeof th->err, "%s", gv_errmsg());
        goto done;
    }
    size_t n = res.n;
    double p0, t0;
    if (cell_mean(res.y, phi, res.T, n, run->bottom_lo, run->bottom_hi, &p0, &t0)) {
        th->rho0 = p0;
        th->T0 = t0;
    }
    th->y_exp = res.y_exp;
    double rmax = 0;
    for (size_t c = 0; c < run->ncell; c++)
        if (run->rho[c] > rmax) rmax = run->rho[c];
    double s2 = 0;
    int k = 0;
    for (size_t c = 0; c < run->ncell; c++) {
        double lo = run->y_lo[c], hi = lo + run->cell_h;
        if (lo < run->bottom_hi - 1e-12 || !(run->rho[c] >= 0.1 * rmax) || !(run->T[c] > 0))
            continue;
        double pm, tm;
        if (!cell_mean(res.y, phi, res.T, n, lo, hi, &pm, &tm)) continue;
        double d = tm / run->T[c] - 1;
        s2 += d * d;
        k++;
    }
    th->ncells = k;
    th->dist = k ? sqrt(s2 / k) : NAN;
    th->valid = res.valid;
    th->converged = res.converged;
    th->ok = 1;
done:
    free(phi);
    haff_result_free(&res);
}

static cJSON *ms_json(gv_ms v)
{
    cJSON *o = cJSON_CreateObject();
    if (!o) return NULL;
    if (isfinite(v.mean))
        cJSON_AddNumberToObject(o, "mean", v.mean);
    else
        cJSON_AddNullToObject(o, "mean");
    if (isfinite(v.sem))
        cJSON_AddNumberToObject(o, "sem", v.sem);
    else
        cJSON_AddNullToObject(o, "sem");
    return o;
}

void haff_json_num_or_null(cJSON *o, const char *k, double v)
{
    if (isfinite(v))
        cJSON_AddNumberToObject(o, k, v);
    else
        cJSON_AddNullToObject(o, k);
}

static void csv_num(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, ",%.10g", v);
    else
        fputc(',', f);
}

/* See haff_compare.h. */
int haff_read_mdruns(char **paths, int npaths, gv_mdrun **runs, size_t *n)
{
    return haff_read_mdruns_view(paths, npaths, "lab", "pooled", runs, n);
}

/* See haff_compare.h. */
int haff_read_mdruns_view(char **paths, int npaths, const char *frame, const char *temperature,
                          gv_mdrun **runs, size_t *n)
{
    size_t cap = 0;
    int rc = GV_OK;
    for (int m = 0; m < npaths && !rc; m++) {
        char **dirs;
        size_t nd;
        rc = gv_mdrun_find(paths[m], &dirs, &nd);
        for (size_t k = 0; !rc && k < nd; k++) {
            if (*n == cap) {
                cap = cap ? 2 * cap : 64;
                gv_mdrun *nr = realloc(*runs, cap * sizeof *nr);
                if (!nr) {
                    rc = GV_FAIL(GV_ENOMEM, "out of memory");
                    break;
                }
                *runs = nr;
            }
            rc = gv_mdrun_read_view(dirs[k], frame, temperature, &(*runs)[*n]);
            if (!rc) (*n)++;
        }
        gv_mdrun_free_list(dirs, nd);
    }
    return rc;
}

/* See haff_compare.h. */
int haff_mdrun_fluidised(const gv_mdrun *R)
{
    return R->y_exp.mean > 2 * (isfinite(R->y_exp.sem) ? R->y_exp.sem : 0) && R->y_exp.mean > 0;
}

/* See haff_compare.h. */
int haff_compare_main(int argc, char **argv)
{
    char **mdpaths = calloc((size_t)argc, sizeof *mdpaths);
    char **sets = calloc((size_t)argc, sizeof *sets);
    const char *closures[MAX_CLOSURES] = {"qi", "haff", "kinetic"};
    int nclos = 3, nmd = 0, nsets = 0, json = 0, rc = GV_OK;
    const char *out_path = NULL, *frame = "lab", *temperature = "pooled", *scene_path = NULL;
    char clos_buf[256], *frag = NULL;
    gv_mdrun *runs = NULL;
    size_t nruns = 0;
    haff_theory *th = NULL;
    if (!mdpaths || !sets) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory");
        goto out;
    }
    for (int i = 2; i < argc && !rc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            goto out;
        } else if (!strcmp(a, "--json")) {
            json = 1;
        } else if (!strcmp(a, "--md") || !strcmp(a, "--closure") || !strcmp(a, "--set") ||
                   !strcmp(a, "-o") || !strcmp(a, "--frame") || !strcmp(a, "--temperature") ||
                   !strcmp(a, "--scene")) {
            if (!v) {
                rc = GV_FAIL(GV_EINVAL, "%s needs a value", a);
                break;
            }
            i++;
            if (!strcmp(a, "--md"))
                mdpaths[nmd++] = (char *)v;
            else if (!strcmp(a, "--frame")) {
                frame = v;
                if (strcmp(v, "lab") && strcmp(v, "plate"))
                    rc = GV_FAIL(GV_EINVAL, "--frame '%s': expected lab or plate", v);
            } else if (!strcmp(a, "--temperature")) {
                temperature = v;
                if (strcmp(v, "pooled") && strcmp(v, "snapshot") && strcmp(v, "internal"))
                    rc = GV_FAIL(GV_EINVAL,
                                 "--temperature '%s': expected pooled, snapshot or internal", v);
            } else if (!strcmp(a, "--scene"))
                scene_path = v;
            else if (!strcmp(a, "--set"))
                sets[nsets++] = (char *)v;
            else if (!strcmp(a, "-o"))
                out_path = v;
            else {
                if (strlen(v) >= sizeof clos_buf) {
                    rc = GV_FAIL(GV_EINVAL, "--closure '%s': too long", v);
                    break;
                }
                snprintf(clos_buf, sizeof clos_buf, "%s", v);
                nclos = 0;
                for (char *tok = strtok(clos_buf, ","); tok && !rc; tok = strtok(NULL, ",")) {
                    if (strcmp(tok, "qi") && strcmp(tok, "haff") && strcmp(tok, "kinetic"))
                        rc = GV_FAIL(GV_EINVAL, "--closure '%s': expected qi, haff or kinetic",
                                     tok);
                    for (int k = 0; !rc && k < nclos; k++)
                        if (!strcmp(closures[k], tok))
                            rc = GV_FAIL(GV_EINVAL, "--closure: '%s' twice", tok);
                    if (!rc && nclos == MAX_CLOSURES)
                        rc = GV_FAIL(GV_EINVAL, "--closure: at most %d", MAX_CLOSURES);
                    if (!rc) closures[nclos++] = tok;
                }
                if (!rc && nclos == 0) rc = GV_FAIL(GV_EINVAL, "--closure: empty list");
            }
        } else {
            rc = GV_FAIL(GV_EINVAL, "unknown argument '%s' (see haff compare --help)", a);
        }
    }
    if (rc) goto out;
    if (nmd == 0) {
        rc = GV_FAIL(GV_EINVAL, "haff compare needs --md DIR (see haff compare --help)");
        goto out;
    }
    /* --set values are checked once on a scratch scene, so a bad one is named up front */
    {
        gv_scene *probe = gv_scene_alloc_all();
        if (!probe) {
            rc = GV_ENOMEM;
            goto out;
        }
        if (scene_path) {
            rc = gv_read_file(scene_path, "scene file ", (size_t)1 << 20, 1, &frag, NULL);
            if (!rc) rc = gv_scene_load_text(probe, frag, scene_path);
        }
        for (int i = 0; !rc && i < nsets; i++) rc = gv_scene_set_kv(probe, sets[i], "--set");
        gv_scene_free(probe);
        if (rc) goto out;
    }
    if (out_path && (rc = gv_check_output_path(out_path, "-o"))) goto out;
    /* read every run before solving anything */
    rc = haff_read_mdruns_view(mdpaths, nmd, frame, temperature, &runs, &nruns);
    if (rc) goto out;
    th = calloc(nruns * (size_t)nclos, sizeof *th);
    if (!th) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory");
        goto out;
    }
    for (size_t r = 0; r < nruns; r++)
        for (int c = 0; c < nclos; c++) haff_compare_solve(&runs[r], closures[c], frag, scene_path, sets, nsets,
                      &th[r * (size_t)nclos + (size_t)c]);

    if (out_path) {
        gv_afile *af = gv_afile_open(out_path);
        if (!af) {
            rc = GV_EIO;
            goto out;
        }
        FILE *f = gv_afile_stream(af);
        gv_provenance pv = {"haff compare", argc, argv, NULL, 0};
        gv_provenance_write_csv(f, &pv);
        fprintf(f, "# md cells in the %s frame, md temperature %s\n", frame, temperature);
        fprintf(f, "run,closure,x,md_rho0,md_rho0_sem,rho0,md_T0,md_T0_sem,T0,md_y_exp,"
                   "md_y_exp_sem,y_exp,profile_distance,bulk_cells,valid,converged,error\n");
        for (size_t r = 0; r < nruns; r++)
            for (int c = 0; c < nclos; c++) {
                const gv_mdrun *R = &runs[r];
                const haff_theory *t = &th[r * (size_t)nclos + (size_t)c];
                fprintf(f, "%s,%s", R->dir, closures[c]);
                csv_num(f, R->x);
                csv_num(f, R->rho0.mean);
                csv_num(f, R->rho0.sem);
                csv_num(f, t->rho0);
                csv_num(f, R->T0.mean);
                csv_num(f, R->T0.sem);
                csv_num(f, t->T0);
                csv_num(f, R->y_exp.mean);
                csv_num(f, R->y_exp.sem);
                csv_num(f, t->y_exp);
                csv_num(f, t->dist);
                fprintf(f, ",%d,%d,%d,", t->ncells, t->valid, t->converged);
                /* the message without commas and quotes, so the row stays one CSV row */
                for (const char *e = t->ok ? "" : t->err; *e; e++)
                    fputc(*e == ',' || *e == '"' || *e == '\n' ? ';' : *e, f);
                fputc('\n', f);
            }
        if (ferror(f)) {
            gv_afile_abort(af);
            rc = GV_FAIL(GV_EIO, "error writing %s", out_path);
            goto out;
        }
        if ((rc = gv_afile_commit(af))) goto out;
    }
    if (json) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "frame", frame);
        cJSON_AddStringToObject(o, "temperature", temperature);
        cJSON *arr = cJSON_AddArrayToObject(o, "runs");
        for (size_t r = 0; o && arr && r < nruns; r++) {
            const gv_mdrun *R = &runs[r];
            cJSON *e = cJSON_CreateObject(), *md = cJSON_CreateObject(), *cl = cJSON_CreateObject();
            if (!e || !md || !cl) break;
            cJSON_AddStringToObject(e, "name", R->name);
            cJSON_AddStringToObject(e, "dir", R->dir);
            cJSON_AddNumberToObject(e, "x", R->x);
            cJSON_AddItemToObject(md, "rho0", ms_json(R->rho0));
            cJSON_AddItemToObject(md, "T0", ms_json(R->T0));
            cJSON_AddItemToObject(md, "y_exp", ms_json(R->y_exp));
            cJSON_AddItemToObject(e, "md", md);
            for (int c = 0; c < nclos; c++) {
                const haff_theory *t = &th[r * (size_t)nclos + (size_t)c];
                cJSON *ce = cJSON_CreateObject();
                if (!ce) break;
                if (t->ok) {
                    haff_json_num_or_null(ce, "rho0", t->rho0);
                    haff_json_num_or_null(ce, "T0", t->T0);
                    haff_json_num_or_null(ce, "y_exp", t->y_exp);
                    haff_json_num_or_null(ce, "profile_distance", t->dist);
                    cJSON_AddNumberToObject(ce, "bulk_cells", t->ncells);
                    cJSON_AddBoolToObject(ce, "valid", t->valid);
                    cJSON_AddBoolToObject(ce, "converged", t->converged);
                } else {
                    cJSON_AddStringToObject(ce, "error", t->err);
                }
                cJSON_AddItemToObject(cl, closures[c], ce);
            }
            cJSON_AddItemToObject(e, "closures", cl);
            cJSON_AddItemToArray(arr, e);
        }
        char *text = o ? gv_json_print(o) : NULL;
        cJSON_Delete(o);
        if (!text) {
            rc = GV_FAIL(GV_ENOMEM, "out of memory writing JSON");
            goto out;
        }
        printf("%s\n", text);
        free(text);
    } else {
        printf("haff compare: %zu md run%s, closures", nruns, nruns == 1 ? "" : "s");
        for (int c = 0; c < nclos; c++) printf(" %s", closures[c]);
        printf("; md cells in the %s frame, md T %s\n", frame, temperature);
        printf("%-18s %6s %-8s %-22s", "run", "x", "", "md (+- sem)");
        for (int c = 0; c < nclos; c++) printf(" %14s", closures[c]);
        printf("\n");
        for (size_t r = 0; r < nruns; r++) {
            const gv_mdrun *R = &runs[r];
            const char *q[4] = {"rho0", "T0", "y_exp", "dist"};
            for (int k = 0; k < 4; k++) {
                char mdv[64] = "";
                gv_ms v = k == 0 ? R->rho0 : k == 1 ? R->T0 : R->y_exp;
                if (k < 3) snprintf(mdv, sizeof mdv, "%.4g +- %.2g", v.mean, v.sem);
                char xs[32] = "";
                if (k == 0) snprintf(xs, sizeof xs, "%.3g", R->x);
                printf("%-18s %6s %-8s %-22s", k == 0 ? R->name : "", xs, q[k], mdv);
                for (int c = 0; c < nclos; c++) {
                    const haff_theory *t = &th[r * (size_t)nclos + (size_t)c];
                    double tv = k == 0 ? t->rho0 : k == 1 ? t->T0 : k == 2 ? t->y_exp : t->dist;
                    if (!t->ok)
                        printf(" %14s", k == 0 ? "(no solution)" : "");
                    else if (k == 3)
                        printf(" %9.3g (%2d)", tv, t->ncells);
                    else
                        printf(" %13.4g%s", tv, t->valid ? " " : "*");
                }
                printf("\n");
            }
        }
        printf("(* the closure's validity check fails; dist: rms of T_theory/T_md - 1 over the "
               "bulk cells, their number in parentheses)\n");
        for (size_t r = 0; r < nruns; r++)
            for (int c = 0; c < nclos; c++) {
                const haff_theory *t = &th[r * (size_t)nclos + (size_t)c];
                if (!t->ok) printf("  %s, %s: %s\n", runs[r].name, closures[c], t->err);
            }
        if (out_path) printf("  wrote %s\n", out_path);
    }
out:
    for (size_t r = 0; r < nruns; r++) gv_mdrun_free(&runs[r]);
    free(runs);
    free(th);
    free(frag);
    free(mdpaths);
    free(sets);
    return rc;
}
