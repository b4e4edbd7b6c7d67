/* blocktri.c: block-tridiagonal LU (blocktri.h). */
#include "blocktri.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void hp_blocktri_free(hp_blocktri *t)
{
    if (!t) return;
    free(t->L);
    free(t->D);
    free(t->U);
    free(t->F);
    free(t->G);
    free(t);
}

hp_blocktri *hp_blocktri_new(size_t nb, size_t bs)
{
    if (nb < 1 || bs < 1 || bs > HP_BLOCK_MAX) return NULL;
    hp_blocktri *t = calloc(1, sizeof *t);
    if (!t) return NULL;
    size_t m = nb * bs * bs;
    t->nb = nb;
    t->bs = bs;
    t->L = calloc(m, sizeof *t->L);
    t->D = calloc(m, sizeof *t->D);
    t->U = calloc(m, sizeof *t->U);
    t->F = calloc(m, sizeof *t->F);
    t->G = calloc(m, sizeof *t->G);
    if (!t->L || !t->D || !t->U || !t->F || !t->G) {
        hp_blocktri_free(t);
        return NULL;
    }
    return t;
}

/* LU of the bs x bs block a in place, row pivots in p; 1 if singular. */
static int lu(double *a, int *p, size_t bs)
{
    double big = 0;
    for (size_t i = 0; i < bs * bs; i++) big = fmax(big, fabs(a[i]));
    if (!(big > 0) || !isfinite(big)) return 1;
    for (size_t k = 0; k < bs; k++) {
        size_t r = k;
        for (size_t i = k + 1; i < bs; i++)
            if (fabs(a[i * bs + k]) > fabs(a[r * bs + k])) r = i;
        p[k] = (int)r;
        if (!(fabs(a[r * bs + k]) > 1e-13 * big)) return 1;
        if (r != k)
            for (size_t c = 0; c < bs; c++) {
                double s = a[k * bs + c];
                a[k * bs + c] = a[r * bs + c];
                a[r * bs + c] = s;
            }
        double inv = 1 / a[k * bs + k];
        for (size_t i = k + 1; i < bs; i++) {
            double l = a[i * bs + k] * inv;
            a[i * bs + k] = l;
            for (size_t c = k + 1; c < bs; c++) a[i * bs + c] -= l * a[k * bs + c];
        }
    }
    return 0;
}

/* v = a^-1 v from lu()'s factors; v with stride s. */
static void lu_solve(const double *a, const int *p, size_t bs, double *v, size_t s)
{
    for (size_t k = 0; k < bs; k++) {
        size_t r = (size_t)p[k];
        if (r != k) {
            double t = v[k * s];
            v[k * s] = v[r * s];
            v[r * s] = t;
        }
    }
    for (size_t i = 1; i < bs; i++) {
        double acc = v[i * s];
        for (size_t k = 0; k < i; k++) acc -= a[i * bs + k] * v[k * s];
        v[i * s] = acc;
    }
    for (size_t i = bs; i-- > 0;) {
        double acc = v[i * s];
        for (size_t k = i + 1; k < bs; k++) acc -= a[i * bs + k] * v[k * s];
        v[i * s] = acc / a[i * bs + i];
    }
}

int hp_blocktri_factor(hp_blocktri *t)
{
    size_t bs = t->bs, b2 = bs * bs;
    double a[HP_BLOCK_MAX * HP_BLOCK_MAX];
    int p[HP_BLOCK_MAX];
    for (size_t j = 0; j < t->nb; j++) {
        memcpy(a, t->D + j * b2, b2 * sizeof *a);
        if (j) { /* D_j - L_j G_{j-1} */
            const double *L = t->L + j * b2, *G = t->G + (j - 1) * b2;
            for (size_t r = 0; r < bs; r++)
                for (size_t k = 0; k < bs; k++) {
                    double l = L[r * bs + k];
                    if (l != 0)
                        for (size_t c = 0; c < bs; c++) a[r * bs + c] -= l * G[k * bs + c];
                }
        }
        if (lu(a, p, bs)) return 1;
        double *Fi = t->F + j * b2; /* the inverse, column by column */
        for (size_t c = 0; c < bs; c++) {
            for (size_t r = 0; r < bs; r++) Fi[r * bs + c] = r == c;
            lu_solve(a, p, bs, Fi + c, bs);
        }
        if (j + 1 < t->nb) { /* G_j = F_j^-1 U_j */
            const double *U = t->U + j * b2;
            double *G = t->G + j * b2;
            for (size_t r = 0; r < bs; r++)
                for (size_t c = 0; c < bs; c++) {
                    double acc = 0;
                    for (size_t k = 0; k < bs; k++) acc += Fi[r * bs + k] * U[k * bs + c];
                    G[r * bs + c] = acc;
                }
        }
    }
    return 0;
}

/* v = M v for a bs x bs M, and v -= M z. */
static void mat_vec(const double *M, double *v, size_t bs)
{
    double w[HP_BLOCK_MAX];
    for (size_t r = 0; r < bs; r++) {
        double acc = 0;
        for (size_t k = 0; k < bs; k++) acc += M[r * bs + k] * v[k];
        w[r] = acc;
    }
    memcpy(v, w, bs * sizeof *v);
}

static void sub_mat_vec(const double *M, const double *z, double *v, size_t bs)
{
    for (size_t r = 0; r < bs; r++) {
        double acc = v[r];
        for (size_t k = 0; k < bs; k++) acc -= M[r * bs + k] * z[k];
        v[r] = acc;
    }
}

/* The same for bs = 3, unrolled (the time-dependent model's blocks). */
static void solve3(const hp_blocktri *t, double *x)
{
    size_t nb = t->nb;
    const double *L = t->L, *F = t->F, *G = t->G;
    for (size_t j = 0; j < nb; j++) {
        double *v = x + 3 * j;
        double b0 = v[0], b1 = v[1], b2 = v[2];
        if (j) {
            const double *l = L + 9 * j, *y = v - 3;
            b0 -= l[0] * y[0] + l[1] * y[1] + l[2] * y[2];
            b1 -= l[3] * y[0] + l[4] * y[1] + l[5] * y[2];
            b2 -= l[6] * y[0] + l[7] * y[1] + l[8] * y[2];
        }
        const double *f = F + 9 * j;
        v[0] = f[0] * b0 + f[1] * b1 + f[2] * b2;
        v[1] = f[3] * b0 + f[4] * b1 + f[5] * b2;
        v[2] = f[6] * b0 + f[7] * b1 + f[8] * b2;
    }
    for (size_t j = nb - 1; j-- > 0;) {
        double *v = x + 3 * j;
        const double *g = G + 9 * j, *z = v + 3;
        v[0] -= g[0] * z[0] + g[1] * z[1] + g[2] * z[2];
        v[1] -= g[3] * z[0] + g[4] * z[1] + g[5] * z[2];
        v[2] -= g[6] * z[0] + g[7] * z[1] + g[8] * z[2];
    }
}

void hp_blocktri_solve(const hp_blocktri *t, double *x)
{
    size_t bs = t->bs, b2 = bs * bs, nb = t->nb;
    if (bs == 3) {
        solve3(t, x);
        return;
    }
    for (size_t j = 0; j < nb; j++) {
        double *v = x + j * bs;
        if (j) sub_mat_vec(t->L + j * b2, v - bs, v, bs);
        mat_vec(t->F + j * b2, v, bs);
    }
    for (size_t j = nb - 1; j-- > 0;) sub_mat_vec(t->G + j * b2, x + (j + 1) * bs, x + j * bs, bs);
}
