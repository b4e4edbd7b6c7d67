/* cmd_paper.c: `haff paper --md DIR -o OUTDIR`: parse (the options, --md a directory, the QI
 * constants of --qi-fit or the shipped calibration read and checked as a scene, -o writable),
 * then compute and write the paper's tables and figure data (analysis/paper.c, which also
 * says what each file holds) and print what was written.
 */
#define _POSIX_C_SOURCE 200809L
#include "cmd_paper.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "commands.h"
#include "compare.h"
#include "gv_error.h"
#include "gv_opt.h"
#include "gv_output.h"
#include "gv_scene.h"
#include "gv_util.h"
#include "haff_solve.h"
#include "paper.h"

#define PAPER_NOPT 3
/* haff paper's options, into a (the parser's and the help's one table). */
static void paper_table(haff_paper_args *a, gv_opt opts[PAPER_NOPT])
{
    const gv_opt t[PAPER_NOPT] = {
        {"--md", NULL, GV_OPT_TEXT, &a->mddir, 0, 0, 0, NULL, "DIR",
         "the md sweeps, laid out as data/md/runs"},
        {"--qi-fit", NULL, GV_OPT_TEXT, &a->fit_path, 0, 0, 0, NULL, "FILE",
         "the QI constants (haff fit --save); default the shipped calibration"},
        {"-o", NULL, GV_OPT_TEXT, &a->outdir, 0, 0, 0, NULL, "OUTDIR",
         "the output directory"},
    };
    memcpy(opts, t, sizeof t);
}

static void usage(FILE *out)
{
    haff_paper_args a;
    gv_opt opts[PAPER_NOPT];
    paper_table(&a, opts);
    fprintf(out, "usage: haff paper --md DIR [--qi-fit FILE] -o OUTDIR\n");
    gv_opt_help(out, opts, PAPER_NOPT);
    fprintf(out,
            "\n"
            "The paper's tables and figure data from md sweeps laid out as data/md/runs (DIR/\n"
            "figs1-4, fig5, gaseous, gamma), with the QI closure (constants from --qi-fit, the\n"
            "fragment `haff fit --save` writes; without it the shipped calibration,\n"
            "data/haff/calibration_qi.scene, embedded) and the kinetic closure (nothing\n"
            "fitted) solved on every run of figs1-4 and fig5 and averaged over md's cells.\n"
            "Writes OUTDIR/intervals.csv, t0_peak.csv, scaling.csv, runs.csv and the figure\n"
            "data fig*.dat for data/paper/plot_paper.gp. `cmake --build build --target\n"
            "reproduce` runs md (reusing data/md), haff fit, this and the plots.\n"
            "An --md holding no run (exit 2) and every output path (a directory, an unwritable\n"
            "name: exit 2) are checked before any work, and the files are written as one set:\n"
            "each complete in a temporary file, all renamed only when every one is written (a\n"
            "failure leaves OUTDIR's previous files as they were).\n");
}

/* The QI constants: --qi-fit's scene text, or the shipped calibration; checked as a scene. */
static int paper_constants(haff_paper_args *a)
{
    int rc = GV_OK;
    a->frag_origin = a->fit_path;
    if (!a->fit_path) { /* the shipped calibration */
        const char *cal = haff_calibration(haff_closure_qi.name, &a->frag_origin);
        if (!(a->frag = malloc(strlen(cal) + 1))) return GV_FAIL(GV_ENOMEM, "out of memory");
        memcpy(a->frag, cal, strlen(cal) + 1);
    } else if ((rc = gv_read_file(a->fit_path, "scene file ", (size_t)1 << 20, 1, &a->frag, NULL))) {
        return rc;
    }
    gv_scene *probe = haff_scene_alloc();
    rc = probe ? gv_scene_load_text(probe, a->frag, gv_esc(a->frag_origin)) : GV_ENOMEM;
    gv_scene_free(probe);
    return rc;
}

/* See cmd_paper.h. */
int haff_paper_parse(int argc, char **argv, haff_paper_args *a, int *help)
{
    memset(a, 0, sizeof *a);
    *help = 0;
    gv_opt opts[PAPER_NOPT];
    paper_table(a, opts);
    int rc = gv_opt_parse(argc, argv, 2, opts, PAPER_NOPT, "haff paper", NULL, NULL, help);
    if (rc || *help) return rc;
    if (!a->mddir || !a->outdir)
        return GV_FAIL(GV_EINVAL, "haff paper needs --md DIR and -o OUTDIR (see --help)");
    struct stat st;
    if (stat(a->mddir, &st) != 0 || !S_ISDIR(st.st_mode))
        return GV_FAIL(GV_EINVAL, "--md %s: not a directory", a->mddir);
    if ((rc = paper_constants(a))) return rc;
    /* an output directory that cannot be made or written is refused before any work */
    if (stat(a->outdir, &st) != 0 && (rc = gv_check_output_path(a->outdir, "-o"))) return rc;
    return GV_OK;
}

void haff_paper_args_free(haff_paper_args *a)
{
    free(a->frag);
    a->frag = NULL;
}

int haff_paper_main(int argc, char **argv)
{
    haff_paper_args a;
    int help = 0, rc = haff_paper_parse(argc, argv, &a, &help);
    if (!rc && help) usage(stdout);
    if (!rc && !help) {
        haff_paper_input in = {a.mddir, a.frag, a.frag_origin, a.outdir, argc, argv};
        size_t n[4];
        if (!(rc = haff_paper_write(&in, n)))
            printf("haff paper: %zu + %zu + %zu + %zu md runs (figs1-4, fig5, gaseous, gamma); "
                   "wrote %s/intervals.csv, t0_peak.csv, scaling.csv, runs.csv and the figure "
                   "data\n",
                   n[0], n[1], n[2], n[3], a.outdir);
    }
    haff_paper_args_free(&a);
    return rc;
}
