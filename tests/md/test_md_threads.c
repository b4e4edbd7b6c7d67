/* test_md_threads.c: the threaded force loop and integrator updates (sys->threads > 1 at
 * n >= MD_THREAD_MIN_N) give the serial trajectory bit for bit.
 *
 * 12000 disks (W = 240, the paper's contact law and radii) start on a triangular lattice of
 * spacing 0.233 cm above the vibrating plate, with random velocities of up to 30 cm/s: the
 * pairs whose radii add up to more than the spacing overlap, so within 150 steps there are
 * thousands of pair contacts at any time (many particles in several), plate contacts,
 * sliding contacts, and a list rebuild every few steps (which renumbers the particles and
 * carries the shear history over; with threads the rebuild runs on them too). Each case runs from the same seed with 1, 2 and 9 threads
 * (9: parts smaller than a row of the cell grid, so that particles receive contributions from
 * two earlier parts; more threads than cores), and with the thread count changed during the
 * run from 2 to 3 (parts of unequal size) to 1 and back to 2 (the pool restarts at each
 * change), and with 2 threads whose learnt splits are skewed to 85/15% of the work before every
 * step. The whole state is compared with memcmp: positions, velocities, forces, the Gear
 * derivatives, the list (its shear history and live entries), the plate histories, contacts
 * and the largest overlap. Rebuilds reorder the particles, but identically in runs that
 * agree, so the arrays compare index by index (the ids are compared too). Both integrators,
 * with the total-shear, the rescaled and the frictionless law. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h"
#include "gv_test.h"
#include "md_test_util.h"

#define N_TEST 12000
#define STEPS 150
#define COLS 1030
#define LATTICE (240.0 / COLS)
#define VMAX 30.0

typedef struct {
    const char *name;
    const md_integrator_type *integ;
    double mu;
    md_shear_rule rule;
} tcase;

/* A value in [-1, 1) from an integer (splitmix64): velocities that do not depend on the
 * particle order. */
static double unit_hash(uint64_t z)
{
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return (double)(z >> 11) / 4503599627370496.0 - 1.0;
}

static md_params case_params(const tcase *c)
{
    md_params p = md_params_default();
    p.n = N_TEST;
    p.width = 240;
    p.mu = c->mu;
    p.shear_rule = c->rule;
    p.integrator = c->integ;

    return p;
}

static int threads_skewed(long s, int arg);

/* Every learnt split of sys set to parts of 85% and 15% of the work, swapped on odd steps (the
 * split changes who does the work, never the results). */
static void skew_splits(md_system *sys, long s)
{
    for (int k = 0; k < MD_SPLITS; k++) {
        sys->split[k].nt = 2;
        sys->split[k].share[0] = s % 2 ? 0.15 : 0.85;
        sys->split[k].share[1] = 1 - sys->split[k].share[0];
    }
}

/* Run a case for STEPS steps; threads_at(s, arg) is the thread count set before step s
 * (s = -1: before the initial force evaluation). Returns the system (NULL on failure);
 * *max_contacts is the most contacts seen after any step. */
static md_system *run_case(const tcase *c, int (*threads_at)(long s, int arg), int arg,
                           long *max_contacts)
{
    md_params p = case_params(c);
    md_system *sys = md_system_alloc(&p);
    if (!sys) return NULL;
    *max_contacts = 0;
    if (md_system_insert(sys, 20261215)) goto fail; /* the radii (and ids) */
    /* a triangular lattice of spacing LATTICE (rows of COLS), pairs whose radii add up to more
     * overlap (about a quarter of the neighbours), with random velocities */
    for (size_t i = 0; i < sys->n; i++) {
        const size_t row = i / COLS, col = i % COLS;
        sys->x[i] = LATTICE * ((double)col + 0.5 * (double)(row % 2));
        sys->y[i] = 0.15 + 0.5 * sqrt(3.0) * LATTICE * (double)row;
        sys->vx[i] = VMAX * unit_hash(2 * (uint64_t)sys->id[i]);
        sys->vy[i] = VMAX * unit_hash(2 * (uint64_t)sys->id[i] + 1);
    }
    md_system_start_vibration(sys);
    sys->threads = threads_at(-1, arg);
    if (c->integ->init(sys)) goto fail;
    for (long s = 0; s < STEPS; s++) {
        sys->threads = threads_at(s, arg);
        if (threads_at == threads_skewed) skew_splits(sys, s);
        if (c->integ->step(sys)) goto fail;
        if (sys->contacts > *max_contacts) *max_contacts = sys->contacts;
    }
    return sys;
fail:
    fprintf(stderr, "%s: %s\n", c->name, gv_errmsg());
    md_system_free(sys);
    return NULL;
}

static int threads_fixed(long s, int arg)
{
    (void)s;
    return arg;
}

/* 2 threads, with the splits skewed before every step (run_case). */
static int threads_skewed(long s, int arg)
{
    (void)s;
    (void)arg;
    return 2;
}

/* 2, then 3 (parts of unequal size), then 1 (serial steps in between), then 2 threads again:
 * the pool restarts at each change. */
static int threads_changing(long s, int arg)
{
    (void)arg;
    if (s < 30) return 2;
    if (s < 75) return 3;
    if (s < 100) return 1;
    return 2;
}

/* memcmp of two arrays of n doubles (both NULL: equal). */
static int same(const void *a, const void *b, size_t bytes)
{
    if (!a || !b) return a == b;
    return bytes == 0 || memcmp(a, b, bytes) == 0;
}

/* Every part of the state that the force loop and the integrators write, bit for bit. */
static void compare(const md_system *a, const md_system *b, const char *what)
{
    char msg[256];
    const size_t n = a->n, nd = n * sizeof(double);
#define CMP(cond, field)                                                                           \
    do {                                                                                           \
        snprintf(msg, sizeof msg, "%s: %s identical", what, field);                                \
        GV_CHECK(cond, msg);                                                                       \
    } while (0)
    CMP(a->steps == b->steps && a->nl.rebuilds == b->nl.rebuilds, "steps and rebuilds");
    CMP(same(a->id, b->id, n * sizeof *a->id), "particle order (id)");
    CMP(same(a->x, b->x, nd) && same(a->y, b->y, nd), "x, y");
    CMP(same(a->vx, b->vx, nd) && same(a->vy, b->vy, nd), "vx, vy");
    CMP(same(a->fx, b->fx, nd) && same(a->fy, b->fy, nd), "fx, fy");
    int gear = 1;
    for (int k = 0; k < 4; k++)
        gear &= same(a->gear.gx[k], b->gear.gx[k], nd) && same(a->gear.gy[k], b->gear.gy[k], nd);
    gear &= same(a->gear.px, b->gear.px, nd) && same(a->gear.py, b->gear.py, nd) && same(a->gear.pvx, b->gear.pvx, nd) &&
            same(a->gear.pvy, b->gear.pvy, nd);
    CMP(gear, "Gear derivatives and predictions");
    CMP(same(a->ds_bot, b->ds_bot, nd) && same(a->ds_top, b->ds_top, nd), "plate shear history");
    const double pa = md_plate_power(a), pb = md_plate_power(b);
    CMP(a->nl.n_bot == b->nl.n_bot && same(a->fb_x, b->fb_x, a->nl.n_bot * sizeof(double)) &&
            same(a->fb_y, b->fb_y, a->nl.n_bot * sizeof(double)) && same(&pa, &pb, sizeof pa),
        "plate forces and power (md_plate_power)");
    const size_t len = a->nl.start[n];
    int list = same(a->nl.start, b->nl.start, (n + 1) * sizeof *a->nl.start);
    list = list && same(a->nl.j, b->nl.j, len * sizeof *a->nl.j);
    list = list && same(a->nl.i, b->nl.i, len * sizeof *a->nl.i);
    list = list && same(a->nl.rs2, b->nl.rs2, len * sizeof *a->nl.rs2);
    CMP(list, "neighbour list (start, i, j, (r_i + r_j)^2)");
    CMP(a->nl.candidates == b->nl.candidates, "candidate pairs of the rebuilds");
    CMP(same(a->nl.x0, b->nl.x0, nd) && same(a->nl.y0, b->nl.y0, nd), "positions at the rebuild");
    CMP(a->nl.n_bot == b->nl.n_bot && a->nl.n_top == b->nl.n_top &&
            same(a->nl.bot, b->nl.bot, a->nl.n_bot * sizeof *a->nl.bot) &&
            same(a->nl.top, b->nl.top, a->nl.n_top * sizeof *a->nl.top),
        "plate lists");
    CMP(list && same(a->nl.ds, b->nl.ds, len * sizeof *a->nl.ds), "pair shear history nb_ds");
    CMP(a->nl.n_live == b->nl.n_live && same(a->nl.live, b->nl.live, a->nl.n_live * sizeof *a->nl.live),
        "live list");
    CMP(a->contacts == b->contacts, "contacts");
    CMP(same(&a->max_overlap, &b->max_overlap, sizeof a->max_overlap), "max_overlap");
#undef CMP
}

static void test_case(const tcase *c)
{
    long mc1 = 0, mc2 = 0, mc9 = 0, mcv = 0, mck = 0;
    md_system *s1 = run_case(c, threads_fixed, 1, &mc1);
    md_system *s2 = run_case(c, threads_fixed, 2, &mc2);
    md_system *s9 = run_case(c, threads_fixed, 9, &mc9);
    md_system *sv = run_case(c, threads_changing, 0, &mcv);
    md_system *sk = run_case(c, threads_skewed, 0, &mck);
    char what[160];
    snprintf(what, sizeof what, "%s: all runs completed", c->name);
    GV_CHECK(s1 && s2 && s9 && sv && sk, what);
    if (s1 && s2 && s9 && sv && sk) {
        printf("  %-22s %ld steps, %ld rebuilds, most contacts %ld (%ld at the end, %ld live, %zu "
               "on the "
               "bottom list), max overlap %.3g cm\n",
               c->name, s1->steps, s1->nl.rebuilds, mc1, s1->contacts, (long)s1->nl.n_live, s1->nl.n_bot,
               s1->max_overlap);
        /* the test means something: contacts, rebuilds, the threaded path taken */
        snprintf(what, sizeof what, "%s: thousands of contacts, several rebuilds", c->name);
        GV_CHECK(mc1 > 1000 && s1->nl.rebuilds >= 3, what);
        snprintf(what, sizeof what, "%s: the threaded runs used the pool", c->name);
        GV_CHECK(s1->pool == NULL && s2->pool && s9->pool && sv->pool && s2->threads == 2 &&
                     s9->threads == 9 && sv->threads == 2,
                 what);
        snprintf(what, sizeof what, "%s, 2 threads vs 1", c->name);
        compare(s1, s2, what);
        snprintf(what, sizeof what, "%s, 9 threads vs 1", c->name);
        compare(s1, s9, what);
        snprintf(what, sizeof what, "%s, 2, 3, 1, 2 threads vs 1", c->name);
        compare(s1, sv, what);
        snprintf(what, sizeof what, "%s, 2 threads with skewed splits vs 1", c->name);
        compare(s1, sk, what);
        snprintf(what, sizeof what, "%s: the most contacts agree", c->name);
        GV_CHECK(mc1 == mc2 && mc1 == mc9 && mc1 == mcv && mc1 == mck, what);
    }
    md_system_free(s1);
    md_system_free(s2);
    md_system_free(s9);
    md_system_free(sv);
    md_system_free(sk);
}

/* The learnt splits: bounds at multiples of 8 in order; equal parts before any learning;
 * shares that converge to the parts' speeds; a fifth of a share at most per call; a floor of
 * a quarter of an equal share. */
static void test_split(void)
{
    md_split sp = {0};
    size_t lo[4];
    md_split_parts(&sp, 1001, 3, lo);
    GV_CHECK(lo[0] == 0 && lo[1] == 336 && lo[2] == 664 && lo[3] == 1001,
             "md_split_parts: equal parts of 1001 into 3 before learning (0, 336, 664, 1001)");
    const double amount[2] = {500, 500}, sec[2] = {2e-3, 1e-3};
    md_split_learn(&sp, 2, amount, sec);
    GV_CHECK(sp.nt == 2 && fabs(sp.share[0] - (0.5 + 0.2 * (1.0 / 3 - 0.5))) < 1e-12 &&
                 fabs(sp.share[0] + sp.share[1] - 1) < 1e-12,
             "md_split_learn: a fifth of the way to the shares of equal times");
    for (int k = 0; k < 100; k++) {
        md_split_parts(&sp, 1000, 2, lo);
        const double a[2] = {(double)lo[1], (double)(lo[2] - lo[1])};
        const double t[2] = {a[0] / 1.0, a[1] / 2.0}; /* part 1 twice as fast */
        md_split_learn(&sp, 2, a, t);
    }
    GV_CHECK(fabs(sp.share[0] - 1.0 / 3) < 1e-3 && lo[1] % 8 == 0 && lo[1] >= 328 &&
                 lo[1] <= 336,
             "md_split_learn: converges to shares 1/3, 2/3 for speeds 1 : 2 (bound a multiple of 8)");
    md_split one = {0};
    const double slow[2] = {1.0, 1e-3};
    md_split_learn(&one, 2, amount, slow);
    GV_CHECK(one.share[0] >= 0.4 - 1e-9, "md_split_learn: one slow call moves a share by a fifth at most");
    for (int k = 0; k < 200; k++) md_split_learn(&one, 2, amount, slow);
    GV_CHECK(one.share[0] > 0.1, "md_split_learn: no part is starved of work");
}

/* Below MD_THREAD_MIN_N the serial code runs whatever sys->threads says. */
static void test_small(void)
{
    tcase c = {"small", &md_integrator_gear, 0.2, MD_SHEAR_TOTAL};
    md_params p = case_params(&c);
    p.n = MD_THREAD_MIN_N - 1;
    p.width = 200;
    md_system *sys = md_system_alloc(&p);
    GV_CHECK(sys && !md_system_insert(sys, 7), "small system inserted");
    if (!sys) return;
    sys->threads = 2;
    int ok = !c.integ->init(sys);
    for (int s = 0; ok && s < 10; s++) ok = !c.integ->step(sys);
    GV_CHECK(ok && sys->pool == NULL, "n < MD_THREAD_MIN_N: no pool, serial code");
    md_system_free(sys);
}

/* md_run_layout: runs at a time and threads per run, the shortest estimated time. */
static void test_layout(void)
{
    static const struct {
        long n, runs;
        int avail, jobs, threads;
    } c[] = {
        {50, 3, 2, 2, 1},          /* small: runs side by side only */
        {MD_THREAD_MIN_N - 1, 1, 2, 1, 1}, /* below the threshold: no threads */
        {100000, 1, 2, 1, 2},      /* one run: both cores in it */
        {100000, 2, 2, 2, 1},      /* two runs, two cores: side by side (time 1 < 2 / 1.4) */
        {100000, 3, 2, 2, 1},      /* three runs: 2 rounds of two < 3 / 1.4 = 2.14 */
        {100000, 3, 4, 3, 1},      /* one round of three < 2 / 1.4 < 3 / 2.8 */
        {100000, 1, 4, 1, 4},      /* one run, four cores: all four in it */
        {100000, 4, 4, 4, 1},      /* one round of four */
        {100000, 5, 1, 1, 1},      /* one core */
    };
    for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
        int j = 0, t = 0;
        md_run_layout(c[k].n, c[k].runs, c[k].avail, &j, &t);
        char what[160];
        snprintf(what, sizeof what, "md_run_layout(N = %ld, runs = %ld, cores = %d) = %d x %d (got %d x %d)",
                 c[k].n, c[k].runs, c[k].avail, c[k].jobs, c[k].threads, j, t);
        GV_CHECK(j == c[k].jobs && t == c[k].threads && j * t <= c[k].avail, what);
    }
    GV_CHECK(md_cores() >= 1, "md_cores: at least one core");
}

int main(void)
{
    const tcase cases[] = {
        {"gear, total shear", &md_integrator_gear, 0.2, MD_SHEAR_TOTAL},
        {"verlet, total shear", &md_integrator_verlet, 0.2, MD_SHEAR_TOTAL},
        {"gear, rescaled shear", &md_integrator_gear, 0.2, MD_SHEAR_RESCALE},
        {"gear, frictionless", &md_integrator_gear, 0, MD_SHEAR_TOTAL},
        {"verlet, frictionless", &md_integrator_verlet, 0, MD_SHEAR_TOTAL},
    };
    printf("# %d particles, W = 240, %d steps, threads 1, 2, 9 and 2/3/1/2\n", N_TEST, STEPS);
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) test_case(&cases[k]);
    test_small();
    test_split();
    test_layout();
    return gv_test_summary("test_md_threads");
}
