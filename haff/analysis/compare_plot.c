/* compare_plot.c: the figure of `haff compare --plot FILE.png` (see compare_plot.h).
 *
 * For each run: the closures are solved on the run's scene (haff_solve_on_run), md's shown
 * cells and every profile are written as whitespace-separated columns into a temporary
 * directory, with a gnuplot script generated for this run (nothing from the user enters the
 * script but the run's name, and that as a gnuplot single-quoted string: ' doubled, every
 * control byte as the text \xNN). gnuplot runs in that directory (fork, chdir, exec of the
 * gnuplot found on PATH) with the PNG on its standard output, which is the temporary file of a
 * gv_afile in the destination directory: committed (renamed) when gnuplot exits with 0 and
 * wrote something, removed otherwise, with gnuplot's stderr in the error message.
 */
#define _POSIX_C_SOURCE 200809L
#include "compare_plot.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "gv_error.h"
#include "gv_keys.h"
#include "gv_output.h"
#include "gv_scene.h"
#include "compare.h"
#include "haff_solve.h"

#define OCCUPIED 0.01    /* md cells shown: area fraction >= this fraction of the run's largest */
#define WIDEN 10.0       /* the theories widen md's T axis by at most this factor each way */
#define OUT_POINTS "801" /* profile points of each closure */
#define MAX_CLOS HAFF_MAX_CLOSURES
#define NAME_MAX_BYTES 96 /* of a run's name in a file name */
#define PATH_BYTES 4352

/* One closure on the run being drawn. */
typedef struct {
    const char *name;
    int ok, uncal;
    haff_result res;
    double *phi;
    double tmin, tmax, pmax; /* its T and phi over the height axis */
} curve;

/* The axes of one figure, and md's own T range. */
typedef struct {
    double y0, y1, phi1, t0, t1, md_t0, md_t1;
    int tlog;
} axes;

/* ---------------------------------------------------------------- gnuplot on PATH */

/* The first executable regular file PATH/prog (an empty entry: the current directory; no
 * PATH: /usr/local/bin:/usr/bin:/bin) as an absolute path into buf; 0 if there is none. */
static int find_on_path(const char *prog, char *buf, size_t size)
{
    const char *path = getenv("PATH");
    if (!path) path = "/usr/local/bin:/usr/bin:/bin";
    char cwd[PATH_BYTES / 2] = "";
    for (const char *p = path;;) {
        const char *e = strchr(p, ':');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        const char *d = n ? p : ".";
        int dn = n ? (int)n : 1;
        if (d[0] != '/' && !cwd[0] && !getcwd(cwd, sizeof cwd)) cwd[0] = '\0';
        int w = d[0] == '/' ? snprintf(buf, size, "%.*s/%s", dn, d, prog)
                            : snprintf(buf, size, "%s/%.*s/%s", cwd, dn, d, prog);
        struct stat st;
        if (w > 0 && (size_t)w < size && (d[0] == '/' || cwd[0]) && stat(buf, &st) == 0 &&
            S_ISREG(st.st_mode) && access(buf, X_OK) == 0)
            return 1;
        if (!e) return 0;
        p = e + 1;
    }
}

/* See compare_plot.h. */
int haff_compare_plot_check(const char *png)
{
    char gp[PATH_BYTES];
    if (!find_on_path("gnuplot", gp, sizeof gp))
        return GV_FAIL(GV_EINVAL, "--plot needs gnuplot (apt-get install gnuplot-nox)");
    return gv_check_output_path(png, "--plot");
}

/* ---------------------------------------------------------------- paths and scenes */

/* png with "-name" (sanitized, cut) and suffix k (0: none) before a final ".png". */
static char *figure_path(const char *png, const char *name, size_t k)
{
    size_t n = strlen(png), stem = n;
    if (n >= 4 && !strcmp(png + n - 4, ".png")) stem = n - 4;
    size_t cap = n + NAME_MAX_BYTES + 32;
    char *s = malloc(cap);
    if (!s) return NULL;
    size_t w = (size_t)snprintf(s, cap, "%.*s-", (int)stem, png);
    for (const char *c = name; *c && w < stem + 1 + NAME_MAX_BYTES; c++) {
        int keep = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
                   (*c >= '0' && *c <= '9') || *c == '.' || *c == '_' || *c == '-';
        s[w++] = keep ? *c : '_';
    }
    if (k) w += (size_t)snprintf(s + w, cap - w, "-%zu", k);
    snprintf(s + w, cap - w, "%s", png + stem);
    return s;
}

/* See compare_plot.h. */
char **haff_compare_plot_paths(const char *png, const gv_mdrun *runs, size_t nruns)
{
    char **p = calloc(nruns ? nruns : 1, sizeof *p);
    if (!p) return NULL;
    for (size_t i = 0; i < nruns; i++) {
        for (size_t k = 0;; k = k ? k + 1 : 2) {
            p[i] = i ? figure_path(png, runs[i].name, k) : strdup(png);
            if (!p[i]) {
                gv_mdrun_free_list(p, i);
                return NULL;
            }
            size_t j = 0;
            while (j < i && strcmp(p[j], p[i])) j++;
            if (j == i) break;
            free(p[i]);
        }
    }
    return p;
}

/* The scene haff_solve_on_run builds for a closure, without the closure (*sc to free). */
static int run_scene(const gv_mdrun *run, const char *frag, const char *frag_path, char **sets,
                     int nsets, gv_scene **sc)
{
    *sc = haff_scene_alloc();
    int rc = *sc ? GV_OK : GV_ENOMEM;
    if (!rc) rc = gv_mdrun_apply_scene(run, *sc);
    if (!rc && frag) rc = gv_scene_load_text(*sc, frag, frag_path);
    for (int i = 0; !rc && i < nsets; i++) rc = gv_scene_set_kv(*sc, sets[i], "--set");
    return rc;
}


/* The figure's title: md's run and its scene (the keys it set, the rest md's defaults); A is
 * the amplitude the run used, x / f (a run given x has the scene's A beside it unused). */
static int scene_title(const gv_mdrun *run, char *buf, size_t n)
{
    gv_scene *sc;
    int rc = run_scene(run, NULL, NULL, NULL, 0, &sc);
    if (!rc)
        snprintf(buf, n,
                 "md run %.200s: N = %ld grains, W = %g cm, A = %g cm, f = %g Hz, "
                 "x = A f = %g cm/s",
                 run->name, gv_scene_int(sc, "N"), gv_scene_real(sc, "W"),
                 run->x / gv_scene_real(sc, "f"), gv_scene_real(sc, "f"), run->x);
    gv_scene_free(sc);
    return rc;
}

/* ---------------------------------------------------------------- data files */

static FILE *dir_open(const char *dir, const char *name, const char *mode)
{
    char p[PATH_BYTES];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return fopen(p, mode);
}

static int close_checked(FILE *f, const char *dir, const char *name)
{
    int bad = ferror(f);
    if (fclose(f) != 0 || bad)
        return GV_FAIL(GV_EIO, "cannot write %s/%s: %s", dir, name, strerror(errno));
    return GV_OK;
}

static void put_num(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, " %.9g", v);
    else
        fputs(" NaN", f);
}

static double finite_or_0(double v)
{
    return isfinite(v) ? v : 0;
}

/* md's shown cells into DIR/md.dat (cell centre, phi, its sem, T, its sem) and their ranges
 * into *ax. GV_EINVAL for a run without an occupied cell. */
static int md_write(const char *dir, const gv_mdrun *R, axes *ax)
{
    double pmax = 0;
    for (size_t c = 0; c < R->ncell; c++)
        if (R->rho[c] > pmax) pmax = R->rho[c];
    if (!(pmax > 0)) return GV_FAIL(GV_EINVAL, "--plot: md run %s has no occupied cell", R->dir);
    FILE *f = dir_open(dir, "md.dat", "w");
    if (!f) return GV_FAIL(GV_EIO, "cannot create %s/md.dat: %s", dir, strerror(errno));
    *ax = (axes){0, -INFINITY, 0, INFINITY, -INFINITY, INFINITY, -INFINITY, 0};
    for (size_t c = 0; c < R->ncell; c++) {
        if (!(R->rho[c] >= OCCUPIED * pmax)) continue;
        double ps = finite_or_0(R->rho_sem[c]), T = R->T[c], ts = finite_or_0(R->T_sem[c]);
        fprintf(f, "%.9g", R->y_lo[c] + 0.5 * R->cell_h);
        put_num(f, R->rho[c]);
        put_num(f, ps);
        put_num(f, T);
        put_num(f, ts);
        fputc('\n', f);
        if (R->y_lo[c] < ax->y0) ax->y0 = R->y_lo[c];
        if (R->y_lo[c] + R->cell_h > ax->y1) ax->y1 = R->y_lo[c] + R->cell_h;
        if (R->rho[c] + ps > ax->phi1) ax->phi1 = R->rho[c] + ps;
        if (!(T > 0) || !isfinite(T)) continue;
        double lo = T - ts > 0 ? T - ts : T;
        if (lo < ax->md_t0) ax->md_t0 = lo;
        if (T + ts > ax->md_t1) ax->md_t1 = T + ts;
    }
    if (!(ax->md_t0 <= ax->md_t1)) ax->md_t0 = 1, ax->md_t1 = 10; /* md has no T */
    double margin = fmax(R->cell_h, 0.04 * (ax->y1 - ax->y0));
    ax->y1 += margin;
    if (ax->y0 < 0) ax->y0 -= margin;
    return close_checked(f, dir, "md.dat");
}

/* Closure k on the run: solved, written to DIR/th<k>.dat (y, phi, T) when it has a solution,
 * its ranges over the height axis. GV_OK unless a file cannot be written or the scene is bad
 * (no solution is cv->ok = 0). */
static int curve_make(const char *dir, int k, curve *cv, const gv_mdrun *R, const char *cname,
                      const char *frag, const char *frag_path, char **sets, int nsets,
                      const axes *ax)
{
    cv->name = cname;
    cv->tmin = INFINITY;
    cv->tmax = -INFINITY;
    cv->pmax = 0;
    gv_scene *sc; /* a scene that cannot be built is an error, a closure without a solution not */
    int rc = run_scene(R, frag, frag_path, sets, nsets, &sc);
    gv_scene_free(sc);
    if (rc) return rc;
    cv->ok = haff_solve_on_run(R, cname, frag, frag_path, sets, nsets, OUT_POINTS, &cv->res,
                               &cv->phi) == GV_OK &&
             cv->res.n > 0;
    cv->uncal = cv->ok && cv->res.uncalibrated; /* qi, haff at Haff's constants of 1 */
    if (!cv->ok) return GV_OK;
    char name[16];
    snprintf(name, sizeof name, "th%d.dat", k);
    FILE *f = dir_open(dir, name, "w");
    if (!f) return GV_FAIL(GV_EIO, "cannot create %s/%s: %s", dir, name, strerror(errno));
    for (size_t i = 0; i < cv->res.n; i++) {
        double y = cv->res.y[i], p = cv->phi[i], T = cv->res.T[i];
        fprintf(f, "%.9g", y);
        put_num(f, p);
        put_num(f, T);
        fputc('\n', f);
        if (!(y >= ax->y0 && y <= ax->y1)) continue;
        if (p > cv->pmax) cv->pmax = p;
        if (T > 0 && T < cv->tmin) cv->tmin = T;
        if (T > cv->tmax) cv->tmax = T;
    }
    return close_checked(f, dir, name);
}

/* The axes from md's ranges and the theories': phi from 0 to above the largest; T md's range,
 * widened by the T of every theory in md's units (not qi, haff uncalibrated) inside
 * [md's lowest / WIDEN, md's highest * WIDEN] (a value outside widens nothing), log when it
 * spans more than a factor 10. */
static void axes_fit(axes *ax, const curve *cv, int nc)
{
    double lo = ax->md_t0, hi = ax->md_t1, pmax = ax->phi1;
    for (int k = 0; k < nc; k++) {
        if (!cv[k].ok) continue;
        pmax = fmax(pmax, cv[k].pmax);
        for (size_t i = 0; !cv[k].uncal && i < cv[k].res.n; i++) {
            double y = cv[k].res.y[i], T = cv[k].res.T[i];
            if (!(y >= ax->y0 && y <= ax->y1 && T >= ax->md_t0 / WIDEN && T <= ax->md_t1 * WIDEN))
                continue;
            lo = fmin(lo, T);
            hi = fmax(hi, T);
        }
    }
    ax->phi1 = 1.08 * pmax;
    ax->tlog = lo > 0 && hi / lo > 10;
    if (ax->tlog) {
        lo /= 1.15, hi *= 1.15;
    } else {
        double pad = hi > lo ? 0.06 * (hi - lo) : 0.25 * hi + 1;
        lo = lo - pad > 0 ? lo - pad : 0;
        hi += pad;
    }
    ax->t0 = lo;
    ax->t1 = hi;
}

/* ---------------------------------------------------------------- the script */

/* A gnuplot single-quoted string of the formatted text: ' doubled, control bytes as \xNN. */
static void gp_str(FILE *f, const char *fmt, ...) GV_PRINTF(2, 3);
static void gp_str(FILE *f, const char *fmt, ...)
{
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    fputc('\'', f);
    for (const unsigned char *c = (const unsigned char *)buf; *c; c++) {
        if (*c == '\'')
            fputs("''", f);
        else if (*c < 0x20 || *c == 0x7f)
            fprintf(f, "\\x%02x", *c);
        else
            fputc(*c, f);
    }
    fputc('\'', f);
}

static const char *closure_colour(const char *name)
{
    const haff_closure *cl = haff_closure_find(name);
    return cl ? cl->colour : "#009e73";
}

/* Is the closure's validity a Knudsen number below 1 (y_fail: where Kn = 1), and solved? */
static int knudsen(const curve *cv)
{
    const haff_closure *cl = haff_closure_find(cv->name);
    return cv->ok && cl && cl->validity == HAFF_VALID_KNUDSEN;
}

/* Does the closure cv (a Knudsen test) reach Kn = 1 below its profile's top? */
static int reaches_kn1(const curve *cv)
{
    const haff_result *r = &cv->res;
    double top = r->y[r->n - 1];
    return isfinite(r->y_fail) && r->y_fail < top - 1e-9 * (1 + fabs(top));
}

/* The legend entries of the closures and the Kn = 1 line in a panel (T: with off-scale notes). */
static void plot_closures(FILE *f, const axes *ax, const curve *cv, int nc, int temp)
{
    for (int k = 0; k < nc; k++) {
        const curve *c = &cv[k];
        const char *cal = c->uncal ? " (uncalibrated), t = r = gamma = a = 1" : "";
        fputs(", \\\n     ", f);
        if (!c->ok) {
            fprintf(f, "keyentry with lines lw 2 lc rgb '%s' title ", closure_colour(c->name));
            gp_str(f, "%s%s: no solution on this scene", c->name, cal);
            continue;
        }
        fprintf(f, "'th%d.dat' using 1:%d with lines lw 2 lc rgb '%s' title ", k, temp ? 3 : 2,
                closure_colour(c->name));
        if (!(c->tmin <= c->tmax))
            gp_str(f, "%s%s: no profile at these heights", c->name, cal);
        else if (temp && (c->tmax < ax->t0 || c->tmin > ax->t1))
            gp_str(f, "%s%s: off scale, T %.2g to %.2g", c->name, cal, c->tmin, c->tmax);
        else
            gp_str(f, "%s%s", c->name, cal);
    }
    for (int k = 0; k < nc; k++) {
        if (!knudsen(&cv[k])) continue;
        double yf = cv[k].res.y_fail;
        fputs(", \\\n     keyentry with lines dt 2 lw 1.5 lc rgb 'gray30' title ", f);
        if (!reaches_kn1(&cv[k]))
            gp_str(f, "Kn < 1 up to the top of the %s profile", cv[k].name);
        else if (yf > ax->y1)
            gp_str(f, "Kn = 1 at y = %.3g cm (%s), above this plot", yf, cv[k].name);
        else
            gp_str(f, "Kn = 1 (%s, y = %.3g cm)", cv[k].name, yf);
    }
    fputc('\n', f);
}

/* The tics of a log axis [lo, hi]: 1, 2, 3, 5, 7 times the powers of 10 over up to two
 * decades, 1, 2, 5 up to four, the powers alone beyond (gnuplot's own: the powers only, so
 * a decade or two would have one label or none). */
static void log_tics(FILE *f, double lo, double hi)
{
    static const double m[5] = {1, 2, 3, 5, 7}, m3[3] = {1, 2, 5};
    const double *ms = hi / lo <= 100 ? m : m3;
    int nm = hi / lo <= 100 ? 5 : hi / lo <= 1e4 ? 3 : 1, first = 1;
    fputs("set ytics (", f);
    for (double p = pow(10, floor(log10(lo))); p <= hi; p *= 10)
        for (int j = 0; j < nm; j++) {
            double v = ms[j] * p;
            if (v < lo || v > hi) continue;
            fprintf(f, "%s'%g' %.9g", first ? "" : ", ", v, v);
            first = 0;
        }
    fputs(")\nset mytics 10\n", f);
}

/* One panel: phi (temp = 0) or T. */
static void panel(FILE *f, const gv_mdrun *R, const axes *ax, const curve *cv, int nc, int temp)
{
    const char *tk = R->temperature;
    const char *tname = !strcmp(tk, "snapshot")   ? "per-snapshot T"
                        : !strcmp(tk, "internal") ? "T less the cell's mean flow"
                                                  : "T pooled over samples";
    if (temp) {
        fprintf(f, "set title '(b) granular temperature T(y)%s'\n", ax->tlog ? ", log scale" : "");
        fprintf(f, "set ylabel 'T (cm^2/s^2); md: %s'\n", tname);
        fprintf(f, "set yrange [%.6g:%.6g]\n", ax->t0, ax->t1);
        if (ax->tlog) {
            fputs("set logscale y\n", f);
            log_tics(f, ax->t0, ax->t1);
        }
    } else {
        fputs("set title '(a) area fraction phi(y)'\nset ylabel 'area fraction phi'\n", f);
        fprintf(f, "set yrange [0:%.6g]\n", ax->phi1);
    }
    fprintf(f, "plot 'md.dat' using 1:%d:%d with yerrorbars pt 7 ps 0.6 lc rgb 'black' title ",
            temp ? 4 : 2, temp ? 5 : 3);
    if (R->runs > 1)
        gp_str(f, "md, mean +- sem of %ld runs", R->runs);
    else
        gp_str(f, "md, one run (no sem)");
    plot_closures(f, ax, cv, nc, temp);
    if (temp && ax->tlog) fputs("unset logscale y\nset ytics autofreq\nset mytics default\n", f);
}

/* The height axis's label: md's frame. */
static void height_label(FILE *f, const gv_mdrun *R)
{
    if (!strcmp(R->frame, "plate"))
        fputs("set xlabel 'height y (cm); md: plate frame (y from the plate at each sample); "
              "theory: y from its wall'\n",
              f);
    else if (!strcmp(R->frame, "lab"))
        fputs("set xlabel 'height y (cm); md: lab frame (y from the plate''s mean position); "
              "theory: y from its wall'\n",
              f);
    else
        fputs("set xlabel 'height y (cm); md: frame not recorded, taken as the lab frame; "
              "theory: y from its wall'\n",
              f);
}

/* DIR/plot.gp for one run. */
static int script_write(const char *dir, const char *title, const gv_mdrun *R, const axes *ax,
                        const curve *cv, int nc)
{
    FILE *f = dir_open(dir, "plot.gp", "w");
    if (!f) return GV_FAIL(GV_EIO, "cannot create %s/plot.gp: %s", dir, strerror(errno));
    fputs("# haff compare --plot: one md run against the closures (written by the program)\n"
          "set terminal pngcairo size 1280,600 font ',10' noenhanced\n"
          "set datafile missing 'NaN'\nset grid\nset key below left Left reverse spacing 1.1 "
          "maxcols 1\n",
          f);
    int rows = 1 + nc;
    for (int k = 0; k < nc; k++) rows += knudsen(&cv[k]);
    fprintf(f, "set bmargin %d\nset multiplot layout 1,2 title ", 4 + (11 * rows + 9) / 10);
    gp_str(f, "%s", title);
    fputs(" . \"\\n\" . ", f);
    gp_str(f,
           "points: md's %g cm cells at their centres (cells under %g%% of the largest area "
           "fraction left out); lines: each closure solved on the run's scene",
           R->cell_h, 100 * OCCUPIED);
    fprintf(f, "\nset xrange [%.6g:%.6g]\n", ax->y0, ax->y1);
    height_label(f, R);
    for (int k = 0; k < nc; k++)
        if (knudsen(&cv[k]) && reaches_kn1(&cv[k]) &&
            cv[k].res.y_fail <= ax->y1)
            fprintf(f,
                    "set arrow 1 from %.9g, graph 0 to %.9g, graph 1 nohead dt 2 lw 1.5 "
                    "lc rgb 'gray30' front\n",
                    cv[k].res.y_fail, cv[k].res.y_fail);
    panel(f, R, ax, cv, nc, 0);
    panel(f, R, ax, cv, nc, 1);
    fputs("unset multiplot\n", f);
    return close_checked(f, dir, "plot.gp");
}

/* ---------------------------------------------------------------- gnuplot */

/* The child: in dir, stdin /dev/null, stdout out_fd, stderr dir/gnuplot.err; exec gp. */
static void gnuplot_child(const char *dir, const char *gp, int out_fd)
{
    int efd = -1, nul = -1;
    if (chdir(dir) == 0 && (efd = open("gnuplot.err", O_WRONLY | O_CREAT | O_TRUNC, 0600)) >= 0 &&
        (nul = open("/dev/null", O_RDONLY)) >= 0 && dup2(nul, 0) >= 0 && dup2(out_fd, 1) >= 0 &&
        dup2(efd, 2) >= 0) {
        execl(gp, "gnuplot", "plot.gp", (char *)NULL);
        static const char m[] = "cannot execute gnuplot\n";
        if (write(2, m, sizeof m - 1) < 0) _exit(127);
    }
    _exit(127);
}

/* Run gnuplot on dir/plot.gp with its output into out_fd. GV_ELIB with its stderr when it
 * fails. */
static int run_gnuplot(const char *dir, const char *gp, int out_fd)
{
    pid_t pid = fork();
    if (pid < 0) return GV_FAIL(GV_EIO, "cannot start gnuplot: %s", strerror(errno));
    if (pid == 0) gnuplot_child(dir, gp, out_fd);
    int st;
    while (waitpid(pid, &st, 0) < 0)
        if (errno != EINTR) return GV_FAIL(GV_EIO, "waiting for gnuplot: %s", strerror(errno));
    if (WIFEXITED(st) && WEXITSTATUS(st) == 0) return GV_OK;
    char msg[1500] = "";
    FILE *e = dir_open(dir, "gnuplot.err", "r");
    if (e) {
        size_t n = fread(msg, 1, sizeof msg - 1, e);
        msg[n] = '\0';
        fclose(e);
    }
    if (WIFEXITED(st))
        return GV_FAIL(GV_ELIB, "gnuplot failed (exit status %d)%s%s", WEXITSTATUS(st),
                       msg[0] ? ":\n" : "", msg);
    return GV_FAIL(GV_ELIB, "gnuplot ended by signal %d%s%s", WTERMSIG(st), msg[0] ? ":\n" : "",
                   msg);
}

/* gnuplot's PNG onto png, atomically. */
static int draw(const char *dir, const char *gp, const char *png)
{
    gv_afile *af = gv_afile_open(png);
    if (!af) return GV_EIO;
    int fd = fileno(gv_afile_stream(af));
    int rc = run_gnuplot(dir, gp, fd);
    struct stat st;
    if (!rc && (fstat(fd, &st) != 0 || st.st_size == 0))
        rc = GV_FAIL(GV_ELIB, "gnuplot wrote no image for %s", png);
    if (rc) {
        gv_afile_abort(af);
        return rc;
    }
    return gv_afile_commit(af);
}

/* ---------------------------------------------------------------- the command */

static int make_tmpdir(char *dir, size_t size)
{
    const char *t = getenv("TMPDIR");
    if (!t || !*t) t = "/tmp";
    if ((size_t)snprintf(dir, size, "%s/haff-plot-XXXXXX", t) >= size) {
        dir[0] = '\0';
        return GV_FAIL(GV_EINVAL, "--plot: TMPDIR '%.200s...' is too long", t);
    }
    if (!mkdtemp(dir)) {
        int e = errno;
        dir[0] = '\0';
        return GV_FAIL(GV_EIO, "--plot: cannot create a temporary directory in %.3000s: %s", t,
                       strerror(e));
    }
    return GV_OK;
}

/* Remove dir and the files in it (only files are made there). */
static void remove_tmpdir(const char *dir)
{
    DIR *d = opendir(dir);
    if (d) {
        struct dirent *e;
        char p[PATH_BYTES];
        while ((e = readdir(d)))
            if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) {
                snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
                unlink(p);
            }
        closedir(d);
    }
    rmdir(dir);
}

/* One run's figure into png; closure k with the scene text frags[k] (origin paths[k]). */
static int plot_run(const char *dir, const char *gp, const char *png, const gv_mdrun *R,
                    const char *const *closures, int nclos, const char *const *frags,
                    const char *const *paths, char **sets, int nsets)
{
    curve cv[MAX_CLOS];
    memset(cv, 0, sizeof cv);
    axes ax;
    char title[600];
    int rc = scene_title(R, title, sizeof title);
    if (!rc) rc = md_write(dir, R, &ax);
    for (int k = 0; !rc && k < nclos; k++)
        rc = curve_make(dir, k, &cv[k], R, closures[k], frags[k], paths[k], sets, nsets, &ax);
    if (!rc) {
        axes_fit(&ax, cv, nclos);
        rc = script_write(dir, title, R, &ax, cv, nclos);
    }
    if (!rc) rc = draw(dir, gp, png);
    for (int k = 0; k < nclos; k++) {
        haff_result_free(&cv[k].res);
        free(cv[k].phi);
    }
    return rc;
}

/* See compare_plot.h. */
int haff_compare_plot_layers(const char *png, const gv_mdrun *runs, size_t nruns,
                             const char *const *closures, int nclos, const char *const *frags,
                             const char *const *frag_paths, char **sets, int nsets)
{
    if (nclos < 1 || nclos > MAX_CLOS)
        return GV_FAIL(GV_EINVAL, "--plot: %d closures (1 to %d)", nclos, MAX_CLOS);
    if (nruns == 0) return GV_FAIL(GV_EINVAL, "--plot: no md run");
    char gp[PATH_BYTES], dir[PATH_BYTES];
    if (!find_on_path("gnuplot", gp, sizeof gp))
        return GV_FAIL(GV_EINVAL, "--plot needs gnuplot (apt-get install gnuplot-nox)");
    char **paths = haff_compare_plot_paths(png, runs, nruns);
    if (!paths) return GV_FAIL(GV_ENOMEM, "out of memory");
    int rc = make_tmpdir(dir, sizeof dir);
    for (size_t r = 0; !rc && r < nruns; r++)
        rc = plot_run(dir, gp, paths[r], &runs[r], closures, nclos, frags, frag_paths, sets, nsets);
    if (dir[0]) remove_tmpdir(dir);
    gv_mdrun_free_list(paths, nruns);
    return rc;
}

/* See compare_plot.h. */
int haff_compare_plot(const char *png, const gv_mdrun *runs, size_t nruns,
                      const char *const *closures, int nclos, const char *frag,
                      const char *frag_path, char **sets, int nsets)
{
    const char *frags[MAX_CLOS], *paths[MAX_CLOS];
    for (int k = 0; k < MAX_CLOS; k++) frags[k] = frag, paths[k] = frag_path;
    return haff_compare_plot_layers(png, runs, nruns, closures, nclos, frags, paths, sets, nsets);
}
