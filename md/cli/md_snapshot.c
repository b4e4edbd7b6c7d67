/* md_snapshot.c: `md snapshot`, pictures of the particle frames md run writes (dump.xyz,
 * md_dump.h): one frame as PNG or GIF, or the frames of one cycle as an animated GIF. Disks
 * are drawn to scale (circles of their radii, equal units in x and y), coloured by speed, the
 * plate at its position. gnuplot draws them (pngcairo, gif animate): md writes the frames and
 * a script to a temporary directory, runs gnuplot and reads the picture from its output into
 * the output file (temporary name, renamed when complete). */
#define _POSIX_C_SOURCE 200809L
#include "md_snapshot.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gv_error.h"
#include "gv_opt.h"
#include "gv_output.h"
#include "gv_util.h"

/* The column layout md writes (md_print_dump); a dump of another layout is refused. */
static const char PROPS[] = "Properties=id:I:1:species:S:1:radius:R:1:pos:R:3:velo:R:3:class:I:1";

/* One frame as read. */
typedef struct {
    size_t n, frame, frames;
    long cycle, bin, nphase;
    double W, A, f, time, phase, yb, vb;
    double *r, *x, *y, *v; /* radius, position, speed |v| */
} snap_frame;

typedef struct {
    snap_frame *fr;
    size_t nfr;
} snap_dump;

static void dump_free(snap_dump *d)
{
    for (size_t k = 0; k < d->nfr; k++) {
        free(d->fr[k].r);
        free(d->fr[k].x);
        free(d->fr[k].y);
        free(d->fr[k].v);
    }
    free(d->fr);
    memset(d, 0, sizeof *d);
}

/* The next line of the buffer (NUL-terminated in place); NULL at its end. */
static char *next_line(char **cur, char *end, int *lineno)
{
    if (*cur >= end) return NULL;
    char *s = *cur, *nl = memchr(s, '\n', (size_t)(end - s));
    if (nl) {
        *nl = '\0';
        *cur = nl + 1;
    } else
        *cur = end;
    (*lineno)++;
    return s;
}

/* The number after " key=" in a comment line (the whole token, finite). */
static int kv_num(const char *line, const char *key, double *out)
{
    size_t kl = strlen(key);
    for (const char *p = line; (p = strstr(p, key)) != NULL; p += kl) {
        if ((p != line && p[-1] != ' ') || p[kl] != '=') continue;
        char *end;
        errno = 0;
        double v = strtod(p + kl + 1, &end);
        if (end == p + kl + 1 || (*end && *end != ' ') || errno || !isfinite(v)) return -1;
        *out = v;
        return 0;
    }
    return -1;
}

/* A whole line of whitespace-separated numbers into v[0..n-1] (token 1, the species, is
 * skipped); -1 unless exactly n + 1 tokens. */
static int particle_line(char *s, double *v, int n)
{
    int k = 0, tok = 0;
    char *save = NULL;
    for (char *t = strtok_r(s, " \t\r", &save); t; t = strtok_r(NULL, " \t\r", &save), tok++) {
        if (tok == 1) continue;
        if (k >= n) return -1;
        char *end;
        errno = 0;
        v[k] = strtod(t, &end);
        if (*end || errno || !isfinite(v[k])) return -1;
        k++;
    }
    return k == n ? 0 : -1;
}

/* The comment line of frame j into fr (its keys and layout). NULL, or what is wrong. */
static const char *frame_header(const char *c, snap_frame *fr, size_t j)
{
    if (!strstr(c, PROPS))
        return "no 'Properties=id:I:1:species:S:1:radius:R:1:pos:R:3:velo:R:3:class:I:1'";
    static const char *const keys[] = {"frame",   "frames",   "cycle", "bin",  "dump_phases",
                                       "W",       "A",        "f",     "time", "phase",
                                       "plate_y", "plate_vy", "N"};
    double v[13];
    for (int k = 0; k < 13; k++)
        if (kv_num(c, keys[k], &v[k])) return keys[k];
    if (v[0] != (double)j) return "frame (frames out of order)";
    if (!(v[1] >= 1 && v[1] == floor(v[1]) && v[1] <= 1e9)) return "frames";
    if (!(v[4] >= 1 && v[3] >= 0 && v[3] < v[4])) return "bin or dump_phases";
    if (!(v[5] > 0 && v[6] >= 0 && v[7] > 0 && v[9] >= 0 && v[9] <= 1)) return "W, A, f or phase";
    if (v[12] != (double)fr->n) return "N (not the particle count above it)";
    fr->frame = j;
    fr->frames = (size_t)v[1];
    fr->cycle = (long)v[2];
    fr->bin = (long)v[3];
    fr->nphase = (long)v[4];
    fr->W = v[5], fr->A = v[6], fr->f = v[7], fr->time = v[8], fr->phase = v[9];
    fr->yb = v[10], fr->vb = v[11];
    return NULL;
}

/* Read an md dump (every frame, every line checked). GV_EINVAL naming the file and line. */
static int read_dump(const char *path, snap_dump *d)
{
    memset(d, 0, sizeof *d);
    char *buf = NULL;
    size_t len = 0, cap = 0;
    int rc = gv_read_file(path, "dump file ", (size_t)4 << 30, 1, &buf, &len);
    if (rc) return rc;
    char *cur = buf, *end = buf + len, *s;
    const int ends_nl = len > 0 && buf[len - 1] == '\n'; /* next_line overwrites it */
    int line = 0;
    const char *why = NULL;
    while (!why && (s = next_line(&cur, end, &line)) != NULL) {
        char *e;
        errno = 0;
        long n = strtol(s, &e, 10);
        if (e == s || *e || errno || n < 1 || n > 10000000) {
            why = "expected the particle count of a frame (not md's dump.xyz, extended XYZ?)";
            break;
        }
        if (d->nfr == cap) {
            cap = cap ? 2 * cap : 16;
            snap_frame *nf = realloc(d->fr, cap * sizeof *nf);
            if (!nf) {
                rc = GV_FAIL(GV_ENOMEM, "out of memory reading '%s'", gv_esc(path));
                break;
            }
            d->fr = nf;
        }
        snap_frame *fr = &d->fr[d->nfr];
        memset(fr, 0, sizeof *fr);
        fr->n = (size_t)n;
        d->nfr++;
        fr->r = malloc(fr->n * sizeof *fr->r);
        fr->x = malloc(fr->n * sizeof *fr->x);
        fr->y = malloc(fr->n * sizeof *fr->y);
        fr->v = malloc(fr->n * sizeof *fr->v);
        if (!fr->r || !fr->x || !fr->y || !fr->v) {
            rc = GV_FAIL(GV_ENOMEM, "out of memory reading '%s'", gv_esc(path));
            break;
        }
        if (!(s = next_line(&cur, end, &line))) {
            why = "the file ends before the frame's comment line (truncated)";
            break;
        }
        const char *bad = frame_header(s, fr, d->nfr - 1);
        if (!bad && d->nfr > 1 && fr->frames != d->fr[0].frames) bad = "frames (not the first's)";
        if (bad) {
            static char msg[160];
            snprintf(msg, sizeof msg, "not the comment line of md's dump frame %zu (%s)",
                     d->nfr - 1, bad);
            why = msg;
            break;
        }
        for (size_t k = 0; !why && k < fr->n; k++) {
            double v[9];
            if (!(s = next_line(&cur, end, &line)) || (cur >= end && !ends_nl))
                why = "the file ends inside a frame (truncated)";
            else if (particle_line(s, v, 9) || v[0] != (double)k || !(v[1] > 0) || v[2] < 0 ||
                     v[2] > fr->W)
                why = "expected 'id X radius x y 0 vx vy 0 class' with ids in order, radius > "
                      "0 and x in [0, W]";
            else {
                fr->r[k] = v[1];
                fr->x[k] = v[2];
                fr->y[k] = v[3];
                fr->v[k] = hypot(v[5], v[6]);
            }
        }
    }
    if (!why && !rc && d->nfr == 0) why = "no frame: an empty file";
    if (!why && !rc && d->fr[d->nfr - 1].frames != d->nfr) {
        static char msg[160];
        snprintf(msg, sizeof msg, "%zu frames where its comment lines announce %zu (truncated)",
                 d->nfr, d->fr[d->nfr - 1].frames);
        why = msg;
        line = 0;
    }
    free(buf);
    if (why && !rc) {
        if (line > 0)
            rc = GV_FAIL(GV_EINVAL, "dump file '%s', line %d: %s", gv_esc(path), line, why);
        else
            rc = GV_FAIL(GV_EINVAL, "dump file '%s': %s", gv_esc(path), why);
    }
    if (rc) dump_free(d);
    return rc;
}

/* The arguments of md snapshot. */
typedef struct {
    int help, cycle;
    long frame, height;
    const char *in, *out;
} snap_args;

static int snap_file_arg(void *ctx, const char *a)
{
    snap_args *o = ctx;
    if (o->in) return GV_FAIL(GV_EINVAL, "more than one dump file: '%s' and '%s'", o->in, a);
    o->in = a;
    return GV_OK;
}

#define SNAP_NOPT 4
static void snap_table(snap_args *o, gv_opt opts[SNAP_NOPT])
{
    const gv_opt t[SNAP_NOPT] = {
        {"-o", NULL, GV_OPT_TEXT, &o->out, 0, 0, 0, NULL, "FILE",
         "the picture, FILE.png or FILE.gif (default snapshot.png; with --cycle snapshot.gif)"},
        {"--frame", NULL, GV_OPT_LONG, &o->frame, 0, 1e9, 0, NULL, "K",
         "the frame to draw (0: the first; default 0); with --cycle, the cycle holding it"},
        {"--cycle", NULL, GV_OPT_FLAG, &o->cycle, 0, 0, 0, NULL, NULL,
         "an animated GIF of the frames of one dumped cycle, in phase order"},
        {"--height", NULL, GV_OPT_LONG, &o->height, 100, 4000, 0, NULL, "PX",
         "the box at most PX pixels high (and 0.9 PX wide; default 1000)"},
    };
    memcpy(opts, t, sizeof t);
}

static void usage_snapshot(FILE *out)
{
    snap_args a;
    gv_opt opts[SNAP_NOPT];
    snap_table(&a, opts);
    fprintf(out, "usage: md snapshot DUMP [-o FILE.png|FILE.gif] [--frame K] [--cycle]\n"
                 "                   [--height PX]\n"
                 "\n"
                 "Draw the particle frames of DUMP (DIR/dump.xyz of md run --dump E): the disks\n"
                 "to scale (circles of their radii, equal units in x and y; a disk across the\n"
                 "periodic seam is drawn on both sides), coloured by speed |v| (colour bar in\n"
                 "cm/s, one scale for every frame drawn, its top the 98th percentile of their\n"
                 "speeds), the plate at its position y_b (grey; dashed: its mean position\n"
                 "y = 0), the frame, cycle, phase, time and drive in the title.\n"
                 "\n");
    gv_opt_help(out, opts, SNAP_NOPT);
    fprintf(out, "\n"
                 "Needs gnuplot (pngcairo and gif terminals). The picture is written to a\n"
                 "temporary name and renamed when complete. Exit status: 0 success, 2 bad input\n"
                 "(a file that is not md's dump, a frame not in it, an unusable -o, no gnuplot;\n"
                 "nothing written), 1 other failure (gnuplot failed).\n");
}

/* The frames to draw: [*first, *first + *count). */
static int pick_frames(const snap_dump *d, const snap_args *a, size_t *first, size_t *count)
{
    if ((size_t)a->frame >= d->nfr)
        return GV_FAIL(GV_EINVAL, "--frame %ld: the dump holds frames 0 to %zu", a->frame,
                       d->nfr - 1);
    *first = (size_t)a->frame;
    *count = 1;
    if (!a->cycle) return GV_OK;
    long c = d->fr[*first].cycle;
    while (*first > 0 && d->fr[*first - 1].cycle == c) (*first)--;
    while (*first + *count < d->nfr && d->fr[*first + *count].cycle == c) (*count)++;
    return GV_OK;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The top of the colour scale: the 98th percentile of the speeds in the frames drawn (a few
 * fast grains above the bed would otherwise leave the bed in one colour; faster ones take the
 * top colour); 1 when all are at rest. */
static double speed_scale(const snap_dump *d, size_t first, size_t count)
{
    size_t n = 0, k = 0;
    for (size_t j = first; j < first + count; j++) n += d->fr[j].n;
    double *v = malloc(n * sizeof *v), top = 0;
    if (!v) return 1;
    for (size_t j = first; j < first + count; j++)
        for (size_t i = 0; i < d->fr[j].n; i++) v[k++] = d->fr[j].v[i];
    qsort(v, n, sizeof *v, cmp_double);
    top = v[(size_t)floor(0.98 * (double)(n - 1))];
    free(v);
    return top > 0 ? top : 1;
}

/* The data file (x y r speed, a block per frame, the disks whose centre is in [0, W]) and
 * the script; images across the seam are circle objects (gnuplot drops a plotted point
 * whose centre is outside the range, and clips objects marked clip). */
static int write_plot(const snap_dump *d, size_t first, size_t count, int gif, long height,
                      const char *dat, FILE *gp)
{
    FILE *f = fopen(dat, "w");
    if (!f) return GV_FAIL(GV_EIO, "cannot write '%s': %s", dat, strerror(errno));
    double vmax = speed_scale(d, first, count), rmax = 0, ylo = INFINITY, yhi = -INFINITY;
    const snap_frame *f0 = &d->fr[first];
    for (size_t j = first; j < first + count; j++) {
        const snap_frame *fr = &d->fr[j];
        for (size_t k = 0; k < fr->n; k++) {
            fprintf(f, "%.9g %.9g %.9g %.9g\n", fr->x[k], fr->y[k], fr->r[k], fr->v[k]);
            rmax = fmax(rmax, fr->r[k]);
            yhi = fmax(yhi, fr->y[k] + fr->r[k]);
        }
        ylo = fmin(ylo, fr->yb);
        fprintf(f, "\n\n");
    }
    if (ferror(f) | (fclose(f) != 0)) return GV_FAIL(GV_EIO, "error writing '%s'", dat);
    const double W = f0->W, A = f0->A, fq = f0->f;
    ylo = fmin(ylo, -A) - 1.5 * rmax; /* the plate 1.5 r_max thick below its lowest point */
    yhi = fmax(yhi, 0) + 2 * rmax;
    /* pixels: the box at most 0.9 height wide and height high, 230 px more for the margins
     * and the colour bar */
    double px = fmin(0.9 * (double)height / W, (double)height / (yhi - ylo));
    int wpx = (int)(px * W) + 230, hpx = (int)(px * (yhi - ylo)) + 130;
    if (wpx < 400) wpx = 400;
    if (px * W < 250) fprintf(gp, "set xtics %.9g\n", W / 2); /* a narrow box: 3 tics */
    if (gif)
        fprintf(gp, "set term gif %s size %d,%d font 'DejaVuSans,10'\n",
                count > 1 ? "animate delay 8 loop 0" : "", wpx, hpx);
    else
        fprintf(gp, "set term pngcairo size %d,%d font 'sans,10'\n", wpx, hpx);
    fprintf(gp,
            "set size ratio -1\nset xrange [0:%.9g]\nset yrange [%.9g:%.9g]\nunset key\n"
            "set xlabel 'x (cm)'\nset ylabel 'y (cm), from the plate''s mean position'\n"
            "set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21918c', 0.75 "
            "'#5ec962', 1 '#fde725')\nset cbrange [0:%.9g]\nset cblabel 'speed |v| (cm/s), the "
            "fastest 2%% in the top colour'\n"
            "set arrow 1 from 0,0 to %.9g,0 nohead dt 2 lc rgb '#d0d0d0' front\n",
            W, ylo, yhi, vmax, W);
    for (size_t j = first; j < first + count; j++) {
        const snap_frame *fr = &d->fr[j];
        fprintf(gp, "unset object\n");
        fprintf(gp,
                "set object 1 rect from 0,%.9g to %.9g,%.9g fc rgb '#7f7f7f' fs solid 1.0 "
                "noborder back\n",
                ylo, W, fr->yb);
        int obj = 2;
        for (size_t k = 0; k < fr->n; k++) {
            double sh = fr->x[k] - fr->r[k] < 0 ? W : fr->x[k] + fr->r[k] > W ? -W : 0;
            if (sh == 0) continue;
            fprintf(gp,
                    "set object %d circle at %.9g,%.9g size %.9g fc palette cb %.9g fs solid "
                    "1.0 border lc rgb '#202020' lw 0.5 clip front\n",
                    obj++, fr->x[k] + sh, fr->y[k], fr->r[k], fr->v[k]);
        }
        fprintf(gp,
                "set title sprintf(\"md: N = %zu, W = %g cm, A = %g cm, f = %g Hz\\nframe %zu, "
                "cycle %ld, phase %.3f, t = %.4f s\\nplate y_b = %+.4f cm, v_b = %+.1f "
                "cm/s\")\n",
                fr->n, W, A, fq, fr->frame, fr->cycle, fr->phase, fr->time,
                /* no "-0.0": values that round to zero print as +0 */
                fabs(fr->yb) < 5e-5 ? 0.0 : fr->yb, fabs(fr->vb) < 0.05 ? 0.0 : fr->vb);
        fprintf(gp,
                "plot '%s' index %zu u 1:2:3:4 w circles lc palette fs solid 1.0 border lc "
                "rgb '#202020'\n",
                dat, j - first);
    }
    return ferror(gp) ? GV_FAIL(GV_EIO, "error writing the gnuplot script") : GV_OK;
}

/* Run gnuplot on the script; its picture (stdout) into out, checked to begin with `magic`. */
static int run_gnuplot(const char *script, const char *errf, const char *magic, gv_afile *out)
{
    char cmd[512];
    snprintf(cmd, sizeof cmd, "gnuplot '%s' 2>'%s'", script, errf);
    fflush(NULL);
    FILE *pp = popen(cmd, "r");
    if (!pp) return GV_FAIL(GV_EIO, "cannot run gnuplot: %s", strerror(errno));
    unsigned char buf[8192], head[6] = {0};
    size_t got, total = 0;
    int werr = 0;
    while ((got = fread(buf, 1, sizeof buf, pp)) > 0) {
        if (total == 0) memcpy(head, buf, got < 6 ? got : 6);
        werr |= fwrite(buf, 1, got, gv_afile_stream(out)) != got;
        total += got;
    }
    int st = pclose(pp);
    if (st != 0 || total < 16 || memcmp(head, magic, strlen(magic))) {
        char msg[300] = "";
        FILE *e = fopen(errf, "r");
        if (e) {
            size_t m = fread(msg, 1, sizeof msg - 1, e);
            msg[m] = '\0';
            fclose(e);
            for (char *q = msg; *q; q++)
                if (*q == '\n') *q = ' ';
        }
        return GV_FAIL(GV_EIO, "gnuplot failed (status %d, %zu bytes of output): %s", st, total,
                       gv_esc(msg));
    }
    return werr ? GV_FAIL(GV_EIO, "error writing the picture") : GV_OK;
}

/* Draw the frames into out (a temporary directory for the data and the script). */
static int draw(const snap_dump *d, size_t first, size_t count, int gif, long height, gv_afile *out)
{
    char dir[] = "/tmp/md-snapshot-XXXXXX", dat[64], gpf[64], errf[64];
    if (!mkdtemp(dir)) return GV_FAIL(GV_EIO, "cannot create a temporary directory in /tmp");
    snprintf(dat, sizeof dat, "%s/frames.dat", dir);
    snprintf(gpf, sizeof gpf, "%s/plot.gp", dir);
    snprintf(errf, sizeof errf, "%s/gnuplot.err", dir);
    FILE *gp = fopen(gpf, "w");
    int rc = gp ? write_plot(d, first, count, gif, height, dat, gp)
                : GV_FAIL(GV_EIO, "cannot write '%s': %s", gpf, strerror(errno));
    if (gp && fclose(gp) != 0 && !rc) rc = GV_FAIL(GV_EIO, "error writing '%s'", gpf);
    if (!rc) rc = run_gnuplot(gpf, errf, gif ? "GIF8" : "\x89PNG", out);
    unlink(dat);
    unlink(gpf);
    unlink(errf);
    rmdir(dir);
    return rc;
}

/* Does path end in ext? */
static int ends_with(const char *path, const char *ext)
{
    size_t n = strlen(path), e = strlen(ext);
    return n > e && !strcmp(path + n - e, ext);
}

/* See md_snapshot.h. */
int md_snapshot_main(int argc, char **argv)
{
    snap_args a;
    memset(&a, 0, sizeof a);
    a.height = 1000;
    gv_opt opts[SNAP_NOPT];
    snap_table(&a, opts);
    int rc =
        gv_opt_parse(argc, argv, 2, opts, SNAP_NOPT, "md snapshot", snap_file_arg, &a, &a.help);
    if (rc) return rc;
    if (a.help) {
        usage_snapshot(stdout);
        return GV_OK;
    }
    if (!a.in) return GV_FAIL(GV_EINVAL, "md snapshot needs a dump file (see md snapshot --help)");
    if (!a.out) a.out = a.cycle ? "snapshot.gif" : "snapshot.png";
    int gif = ends_with(a.out, ".gif");
    if (!gif && !ends_with(a.out, ".png"))
        return GV_FAIL(GV_EINVAL, "-o %s: expected a name ending in .png or .gif", gv_esc(a.out));
    if (a.cycle && !gif)
        return GV_FAIL(GV_EINVAL, "--cycle draws an animation: -o must end in .gif, not '%s'",
                       gv_esc(a.out));
    /* the dump first: a command line naming no dump (tests/fuzz/fuzz_argv_md.c) stops
     * before anything outside is probed or run */
    snap_dump d;
    rc = read_dump(a.in, &d);
    if (rc) return rc;
    size_t first = 0, count = 0;
    rc = pick_frames(&d, &a, &first, &count);
    if (!rc) rc = gv_check_output_path(a.out, "-o");
    if (!rc && system("command -v gnuplot >/dev/null 2>&1") != 0)
        rc = GV_FAIL(GV_EINVAL, "gnuplot was not found on PATH (install gnuplot-nox): md "
                                "snapshot draws with it");
    gv_afile *out = rc ? NULL : gv_afile_open(a.out);
    if (!rc && !out) rc = GV_EIO;
    if (!rc) rc = draw(&d, first, count, gif, a.height, out);
    if (!rc)
        rc = gv_afile_commit(out);
    else
        gv_afile_abort(out);
    if (!rc && count > 1)
        fprintf(stderr, "md snapshot: frames %zu to %zu of %s (cycle %ld) drawn in %s\n", first,
                first + count - 1, gv_esc(a.in), d.fr[first].cycle, gv_esc(a.out));
    else if (!rc)
        fprintf(stderr, "md snapshot: frame %zu of %s drawn in %s\n", first, gv_esc(a.in),
                gv_esc(a.out));
    dump_free(&d);
    return rc;
}
