/* md_output_phase.c: the phase-resolved and per-species tables of `md run` (fields_phase.csv,
 * phase.csv, fields_species.csv; definitions in md/README.md, Notes N2). Each value is the
 * mean and sem over runs of one run's value (md_observer_phase), as fields.csv does for the
 * time-averaged fields. Written with PREC significant digits: these tables are large (a row
 * per cell and phase bin) and their values carry statistical errors of percents. */
#include "md.h"

#include <math.h>
#include <stdio.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define PREC 7

static const char *const frame_name[2] = {"lab", "plate"};

/* Mean and sem over runs of the value at obs offset `off` (the same in every run: the runs
 * share the layout); *finite counts the runs where it is defined. */
static void obs_stat(const md_result *res, size_t off, double *mean, double *sem, long *finite)
{
    double v[MD_RUNS_MAX];
    size_t nr = (size_t)res->runs;
    if (nr > MD_RUNS_MAX) nr = MD_RUNS_MAX; /* runs <= MD_RUNS_MAX by md_params_validate */
    long k = 0;
    for (size_t r = 0; r < nr; r++) {
        v[r] = res->run[r].obs[off];
        k += isfinite(v[r]) != 0;
    }
    md_mean_sem_finite(v, nr, mean, sem);
    if (finite) *finite = k;
}

/* ",mean,sem" of the value at `off`; returns the runs in which it is defined. */
static long put_ms(FILE *f, const md_result *res, size_t off)
{
    double m, s;
    long k;
    obs_stat(res, off, &m, &s, &k);
    md_out_csv_num(f, m, PREC);
    md_out_csv_num(f, s, PREC);
    return k;
}

/* The offset in obs of p (a pointer into run 0's obs). */
static size_t off_of(const md_result *res, const double *p)
{
    return (size_t)(p - res->run[0].obs);
}

/* The header every table shares: provenance, run identity, drive, phase convention. */
static void common_header(FILE *f, const md_result *res, const gv_provenance *pv)
{
    const md_params *p = &res->p;
    gv_provenance_write_csv(f, pv);
    md_out_identity_line(f, p);
    fprintf(f, "# drive as run: A = %.10g cm, f = %.10g Hz, x = A f = %.10g cm/s\n", p->amp,
            p->freq, p->amp * p->freq);
    fprintf(f,
            "# phase convention: the plate is at y_b(t) = A sin(2 pi f (t - t_0)), t_0 the start "
            "of the vibration, velocity v_b = 2 pi A f cos(2 pi f (t - t_0)); a sample at t is in "
            "bin b = floor(nb phi), phi = frac(f (t - t_0)): bin b covers phases [b/nb, (b+1)/nb) "
            "of the cycle, nb = phase_bins = %ld; mean and sem over %ld runs (%d significant "
            "digits); an empty field is undefined\n",
            p->phase_bins, res->runs, PREC);
}

/* See md_output.h. Rows by frame (lab, plate), bin, cell. */
void md_print_fields_phase(FILE *f, const md_result *res, const gv_provenance *pv)
{
    const md_params *p = &res->p;
    common_header(f, res, pv);
    fprintf(f, "# phase-resolved fields: cells [k h, (k+1) h), h = %.17g, in the lab frame (y from "
               "the plate's mean position) and the plate frame (y from the plate's position at each "
               "sample, vy relative to the plate's); samples = samples in the bin (per run); n = "
               "particle samples in the cell and bin; m_share = the bin's share S_m,b/S_m of the "
               "cell's mass over the window; rho = area fraction over the bin's samples; vx, vy = "
               "mass-weighted mean velocity in the bin; T = the bin's share of the pooled T "
               "(about the cell's time-averaged mean velocity: sum_b m_share T = fields.csv's T); "
               "T_internal = about the bin's own mean velocity (sum_b m_share T_internal = "
               "fields.csv's T_internal); sum_b samples rho / sum_b samples = fields.csv's rho "
               "(each identity per run, so exact in the file for runs = 1)\n",
            p->cell_h);
    fprintf(f, "frame,bin,phase_lo,phase_hi,k,y_lo,y,samples,n,n_sem,m_share,m_share_sem,rho,"
               "rho_sem,vx,vx_sem,vy,vy_sem,T,T_sem,T_internal,T_internal_sem,runs_occupied\n");
    if (res->runs < 1) return;
    const md_obs_dims d = res->run[0].dims;
    const double *bin = md_obs_bin(res->run[0].obs, d, MD_BIN_SAMPLES);
    for (int fr = 0; fr < 2; fr++) {
        size_t c0, top = md_out_used_cells(res, fr ? MD_FRAME_PLATE : MD_FRAME_LAB, &c0);
        size_t off[MD_CB_COUNT];
        for (int q = 0; q < MD_CB_COUNT; q++)
            off[q] = off_of(res, md_obs_cb(res->run[0].obs, d, fr, q));
        for (size_t b = 0; b < d.nb; b++)
            for (size_t c = c0; c < top; c++) {
                size_t cb = c * d.nb + b;
                long k = res->k_first + (long)c;
                double ylo = (double)k * p->cell_h;
                fprintf(f, "%s,%zu,%.10g,%.10g,%ld,%.10g,%.10g,%.10g", frame_name[fr], b,
                        (double)b / (double)d.nb, (double)(b + 1) / (double)d.nb, k, ylo,
                        ylo + 0.5 * p->cell_h, bin[b]);
                static const int order[] = {MD_CB_N,  MD_CB_MSHARE, MD_CB_RHO, MD_CB_VX,
                                            MD_CB_VY, MD_CB_T,      MD_CB_TI};
                long occ = 0;
                for (size_t j = 0; j < sizeof order / sizeof order[0]; j++) {
                    long kk = put_ms(f, res, off[order[j]] + cb);
                    if (order[j] == MD_CB_T) occ = kk;
                }
                fprintf(f, ",%ld\n", occ);
            }
    }
}

/* y_cm of run r in bin b, lab frame (fr 0) or from the plate (fr 1); area-weighted if area. */
static double ycm_bin(const md_run_result *r, int fr, int area, size_t b)
{
    double *o = r->obs;
    double y = md_obs_bin(o, r->dims, area ? MD_BIN_YCMA : MD_BIN_YCM)[b];
    return fr ? y - md_obs_bin(o, r->dims, MD_BIN_YB)[b] : y;
}

/* See md_output.h. Rows by frame and bin: the bottom cell [0, h) and the bed's y_cm. */
void md_print_phase(FILE *f, const md_result *res, const gv_provenance *pv)
{
    const md_params *p = &res->p;
    common_header(f, res, pv);
    fprintf(f, "# per phase bin: samples (per run), y_b and v_b = the plate's mean position and "
               "velocity over the bin's samples; the bottom cell [0, h), h = %.17g, of the frame "
               "(as fields_phase.csv): rho0, vx0, vy0, T0 (the bin's share of the pooled T), "
               "T0_internal; y_cm (mass-weighted) and y_cm_area (each disk weighted by pi r^2) of "
               "the bed, in the lab frame from the plate's mean position, in the plate frame from "
               "the plate's position (y_cm - y_b)\n",
            p->cell_h);
    fprintf(f, "frame,bin,phase_lo,phase_hi,samples,y_b,v_b,rho0,rho0_sem,vx0,vx0_sem,vy0,vy0_sem,"
               "T0,T0_sem,T0_internal,T0_internal_sem,y_cm,y_cm_sem,y_cm_area,y_cm_area_sem\n");
    if (res->runs < 1) return;
    const md_obs_dims d = res->run[0].dims;
    double *o0 = res->run[0].obs;
    const size_t kb = (size_t)(-res->k_first); /* k_first <= 0 < profile_top: in range */
    size_t nr = (size_t)res->runs > MD_RUNS_MAX ? MD_RUNS_MAX : (size_t)res->runs;
    for (int fr = 0; fr < 2; fr++)
        for (size_t b = 0; b < d.nb; b++) {
            fprintf(f, "%s,%zu,%.10g,%.10g", frame_name[fr], b, (double)b / (double)d.nb,
                    (double)(b + 1) / (double)d.nb);
            for (int q = MD_BIN_SAMPLES; q <= MD_BIN_VB; q++)
                md_out_csv_num(f, md_obs_bin(o0, d, q)[b], PREC);
            static const int order[] = {MD_CB_RHO, MD_CB_VX, MD_CB_VY, MD_CB_T, MD_CB_TI};
            for (size_t j = 0; j < sizeof order / sizeof order[0]; j++)
                put_ms(f, res, off_of(res, md_obs_cb(o0, d, fr, order[j])) + kb * d.nb + b);
            for (int area = 0; area < 2; area++) {
                double v[MD_RUNS_MAX], m, s;
                for (size_t r = 0; r < nr; r++) v[r] = ycm_bin(&res->run[r], fr, area, b);
                md_mean_sem_finite(v, nr, &m, &s);
                md_out_csv_num(f, m, PREC);
                md_out_csv_num(f, s, PREC);
            }
            fputc('\n', f);
        }
}

/* The class definitions of fields_species.csv: per class its grains and radius range over
 * the runs. */
static void species_header(FILE *f, const md_result *res)
{
    const md_obs_dims d = res->run[0].dims;
    fprintf(f, "# species classes: the N = %ld grains of each run ranked by radius (ties by "
               "insertion order); class s holds ranks [ceil(s N/K), ceil((s+1) N/K)), K = "
               "species_classes = %zu (2: the smaller and the larger half)\n",
            res->p.n, d.ns);
    for (size_t s = 0; s < d.ns; s++) {
        double cnt = 0, lo = INFINITY, hi = -INFINITY;
        for (long r = 0; r < res->runs; r++) {
            double *o = res->run[r].obs;
            cnt += md_obs_cls(o, d, MD_CLS_COUNT)[s] / (double)res->runs;
            double a = md_obs_cls(o, d, MD_CLS_RMIN)[s], b = md_obs_cls(o, d, MD_CLS_RMAX)[s];
            if (a < lo) lo = a;
            if (b > hi) hi = b;
        }
        fprintf(f, "# class %zu: %.10g grains per run, radii in [%.10g, %.10g] cm over the runs\n",
                s, cnt, lo, hi);
    }
}

/* See md_output.h. Rows by frame, class, bin (-1: the time average, then 0 .. nb-1), cell. */
void md_print_fields_species(FILE *f, const md_result *res, const gv_provenance *pv)
{
    const md_params *p = &res->p;
    common_header(f, res, pv);
    if (res->runs < 1) return;
    species_header(f, res);
    fprintf(f, "# per species class and cell [k h, (k+1) h), h = %.17g, frames as in "
               "fields_phase.csv: rho = the class's area fraction (the classes' rho sum to "
               "fields.csv's), T = the class's pooled T (about the class's own time-averaged mean "
               "velocity in the cell; per bin the bin's share of it); bin -1 (phase [0, 1)): over "
               "the whole window\n",
            p->cell_h);
    fprintf(f, "frame,class,bin,phase_lo,phase_hi,k,y_lo,y,rho,rho_sem,T,T_sem,runs_occupied\n");
    const md_obs_dims d = res->run[0].dims;
    double *o0 = res->run[0].obs;
    for (int fr = 0; fr < 2; fr++) {
        size_t c0, top = md_out_used_cells(res, fr ? MD_FRAME_PLATE : MD_FRAME_LAB, &c0);
        for (size_t s = 0; s < d.ns; s++)
            for (long b = -1; b < (long)d.nb; b++)
                for (size_t c = c0; c < top; c++) {
                    long k = res->k_first + (long)c;
                    double ylo = (double)k * p->cell_h;
                    double plo = b < 0 ? 0 : (double)b / (double)d.nb;
                    double phi = b < 0 ? 1 : (double)(b + 1) / (double)d.nb;
                    fprintf(f, "%s,%zu,%ld,%.10g,%.10g,%ld,%.10g,%.10g", frame_name[fr], s, b, plo,
                            phi, k, ylo, ylo + 0.5 * p->cell_h);
                    size_t i = b < 0 ? s * d.nc + c : (s * d.nc + c) * d.nb + (size_t)b;
                    double *(*at)(double *, md_obs_dims, int, int) = b < 0 ? md_obs_sp : md_obs_spb;
                    put_ms(f, res, off_of(res, at(o0, d, fr, MD_SP_RHO)) + i);
                    long occ = put_ms(f, res, off_of(res, at(o0, d, fr, MD_SP_T)) + i);
                    fprintf(f, ",%ld\n", occ);
                }
    }
}
