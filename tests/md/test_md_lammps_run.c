/* test_md_lammps_run: real LAMMPS (Debian's lmp, installed by the quick start) on a short scene
 * from `md lammps`, and md on the same scene, read back as haff compare reads them; md's and
 * LAMMPS's bottom cell (phi_cell0, T_cell0), y_exp and y_cm_rest must agree within their
 * combined error bars:
 *
 *     |a - b| <= 3.5 sqrt(sem_a^2 + sem_b^2)
 *
 * (8 runs each: the ratio is then close to Student's t with ~14 degrees of freedom, for which
 * P(|t| > 3.5) = 0.0035, so about 1% for the four quantities together on an independent draw:
 * another build of LAMMPS or md. The two codes start from the same grains, which correlates
 * their runs positively and makes the criterion conservative.) The scene is md's default bed
 * (N = 50, W = 1, A = 0.05 cm, f = 50 Hz) with md's integrator and shear rule set to the ones
 * LAMMPS has (verlet, rescale), 10 transient and 50 measured cycles. A wrong mapping is seen:
 * the plate's amplitude x 1.15 in the deck moves LAMMPS's y_exp by ~20% (> 6 combined sems),
 * T without md's factor 1/2 doubles T_cell0 (tests/mutate.sh).
 *
 * Exit 77 (CTest: skipped) when lmp is not in PATH.
 * usage: test_md_lammps_run MD_BINARY HAFF_BINARY SCRATCH_DIR */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h"
#include "gv_mdrun.h"
#include "gv_test.h"
#include "gv_util.h"

static const char scene_text[] = "# test_md_lammps_run: md's default bed, LAMMPS's integrator "
                                 "and shear rule, a short window\n"
                                 "N = 50\nW = 1\nA = 0.05\nf = 50\nseed = 7\nruns = 8\n"
                                 "transient_cycles = 10\nmeasure_cycles = 50\n"
                                 "integrator = verlet\nshear_rule = rescale\n";

/* a and b within 3.5 combined sems (both sems finite and positive) */
static void agree(const char *what, gv_ms a, gv_ms b)
{
    double s = sqrt(a.sem * a.sem + b.sem * b.sem), z = fabs(a.mean - b.mean) / s;
    char msg[256];
    snprintf(msg, sizeof msg,
             "%s: md %.5g +- %.2g, LAMMPS %.5g +- %.2g: |difference| = %.2f "
             "combined sems (at most 3.5)",
             what, a.mean, a.sem, b.mean, b.sem, z);
    printf("# %s\n", msg);
    GV_CHECK(a.sem > 0 && b.sem > 0 && isfinite(s) && z <= 3.5, msg);
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: test_md_lammps_run MD_BINARY HAFF_BINARY SCRATCH_DIR\n");
        return 2;
    }
    if (gv_test_run("command -v lmp", NULL, NULL) != 0) {
        printf("SKIP: lmp (LAMMPS) is not in PATH; the quick start installs it (Debian: "
               "apt-get install lammps)\n");
        return 77;
    }
    const char *md = argv[1], *haff = argv[2], *scratch = argv[3];
    char out_path[4200], err_path[4200], cmd[16384], scene[4200], ldir[4200], mdir[4200];
    if (gv_test_fresh_dir(scratch, out_path, err_path, sizeof out_path)) return 1;
    snprintf(scene, sizeof scene, "%s/scene", scratch);
    snprintf(ldir, sizeof ldir, "%s/lmp_run", scratch);
    snprintf(mdir, sizeof mdir, "%s/md_run", scratch);
    FILE *f = fopen(scene, "w");
    GV_CHECK(f && fputs(scene_text, f) >= 0 && fclose(f) == 0, "the scene written");
    double t0 = gv_now();
    snprintf(cmd, sizeof cmd, "%s lammps %s -o %s --run", md, scene, ldir);
    int st = gv_test_run(cmd, out_path, err_path);
    GV_CHECK(st == 0 && gv_test_file_has(out_path, "8 runs of LAMMPS"),
             "md lammps --run: the deck run by lmp, 8 runs, read back");
    double t1 = gv_now();
    snprintf(cmd, sizeof cmd, "%s run %s -o %s --quiet", md, scene, mdir);
    GV_CHECK(gv_test_run(cmd, out_path, err_path) == 0, "md run on the same scene");
    printf("# LAMMPS %.1f s, md %.1f s (wall, 8 runs each)\n", t1 - t0, gv_now() - t1);
    gv_mdrun a, b;
    int ra = gv_mdrun_read(mdir, &a), rb = gv_mdrun_read(ldir, &b);
    GV_CHECK(ra == GV_OK && rb == GV_OK, "both read with gv_mdrun_read");
    if (ra == GV_OK && rb == GV_OK) {
        GV_CHECK(!strcmp(a.source, "md") && !strcmp(b.source, "lammps") && a.runs == b.runs &&
                     b.ncell >= a.ncell && fabs(a.cell_h - b.cell_h) < 1e-12 &&
                     fabs(a.y_lo[0] - b.y_lo[0]) < 1e-12,
                 "md's run and the LAMMPS run: the same cells (md's fields.csv stops above the "
                 "bed, the LAMMPS run keeps every cell), the same number of runs");
        agree("phi_cell0", a.rho0, b.rho0);
        agree("T_cell0", a.T0, b.T0);
        agree("y_exp", a.y_exp, b.y_exp);
        agree("y_cm_rest", a.y_cm_rest, b.y_cm_rest);
    }
    if (ra == GV_OK) gv_mdrun_free(&a);
    if (rb == GV_OK) gv_mdrun_free(&b);
    /* one table: theory, md and LAMMPS */
    snprintf(cmd, sizeof cmd, "%s compare --md %s --md %s --closure kinetic", haff, mdir, ldir);
    GV_CHECK(gv_test_run(cmd, out_path, err_path) == 0 &&
                 gv_test_file_has(out_path, "lmp_run [lammps]") &&
                 gv_test_file_has(out_path, "md_run "),
             "haff compare: md's run and the LAMMPS run (marked [lammps]) in one table");
    snprintf(cmd, sizeof cmd, "%s compare --md %s --closure kinetic --json", haff, ldir);
    GV_CHECK(gv_test_run(cmd, out_path, err_path) == 0 && gv_test_file_has(out_path, "\"lammps\""),
             "haff compare --json: the run's source is lammps");
    return gv_test_summary("test_md_lammps_run");
}
