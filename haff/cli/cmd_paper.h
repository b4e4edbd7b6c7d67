/* cmd_paper.h: the parse step of `haff paper` (cmd_paper.c): the options, --md a directory,
 * the QI constants read and checked, -o writable, all before any md run is read.
 * haff_paper_main (commands.h) parses with this, then computes and writes (analysis/paper.h);
 * tests/fuzz/fuzz_argv_haff.c calls it directly. */
#ifndef HAFF_CMD_PAPER_H
#define HAFF_CMD_PAPER_H

/* A parsed command line. */
typedef struct {
    const char *mddir, *fit_path, *outdir; /* --md, --qi-fit, -o */
    char *frag;                            /* the QI constants (scene text) */
    const char *frag_origin;               /* --qi-fit, or the shipped calibration's name */
} haff_paper_args;

/* ARGV into *a, validated. *help: -h/--help seen, nothing else done. GV_OK, or GV_EINVAL /
 * GV_ENOMEM (an unreadable --qi-fit: its gv_read_file status) with the message recorded.
 * Free *a with haff_paper_args_free whatever it returns. */
int haff_paper_parse(int argc, char **argv, haff_paper_args *a, int *help);
void haff_paper_args_free(haff_paper_args *a);

#endif
