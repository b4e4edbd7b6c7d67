#!/usr/bin/env bash
# Mutation check: plant small wrong changes in the code, one at a time, rebuild, and run the
# tests that guard it; a mutant must make them fail ("caught"; one that does not compile is
# reported as broken, not counted as caught). Not part of the default suite
# (CTest label "mutation", skipped by CI): about 1 minute per mutant.
#
# Usage: tests/mutate.sh [BUILD_DIR ["N N ..."]]      (default build-mutate; each mutated file is copied
#                                          first and restored after its mutant, and on exit)
# Each line of MUTANTS: file|exact text|replacement|ctest regex of the guarding tests (the
# text and its replacement cannot contain '|': the line is split at every one)
set -u
cd "$(dirname "$0")/.."
build=${1:-build-mutate}
MUTANTS=$(cat <<'EOF'
haff/closures/kinetic_coef_body.h|kcoll = dense ? SCALE(MUL(phi, pc), 2 / M_PI|kcoll = dense ? SCALE(MUL(phi, pc), 2.3 / M_PI|haff_kinetic
haff/closures/kinetic_coef_body.h|T fac = ADDC(SCALE(pc, 0.75 * ope), 1);|T fac = ADDC(SCALE(pc, 0.8 * ope), 1);|haff_kinetic
haff/closures/closure_kinetic.c|double F = (1 + e) * a * m2 - 0.5 * (1 - e * e) * m3 - s * m1;|double F = 1.15 * (1 + e) * a * m2 - 0.5 * (1 - e * e) * m3 - s * m1;|haff_kinetic
haff/closures/closure_kinetic.c|k->c_diss = -k->M * 4 / sqrt(M_PI)|k->c_diss = -k->M * 4.6 / sqrt(M_PI)|haff_kinetic
haff/closures/kinetic_coef_body.h|c->pstar = ADDC(SCALE(pc, ope), 1);|c->pstar = ADDC(SCALE(pc, 0.9 * ope), 1);|haff_kinetic
haff/closures/closure_kinetic.c|double c = r / ((1 + k->e_w) * M2);|double c = r / M2;|haff_kinetic
haff/closures/closure_kinetic.c|*yexp = k->H * (acc + tail - 0.5 * XI_MIN * XI_MIN);|*yexp = 1.15 * k->H * (acc + tail - 0.5 * XI_MIN * XI_MIN);|haff_kinetic
haff/closures/closure_kinetic.c|        return exp(Y[0] - k->c_top * log(xi));|        return exp(Y[0] - 1.15 * k->c_top * log(xi));|haff_kinetic
haff/closures/closure_kinetic.c|    while (nphase < 4 * a0 && nphase < 4096) nphase *= 2;|    while (nphase < 0.5 * a0 && nphase < 4096) nphase *= 2;|haff_kinetic
haff/closures/closure_kinetic.c|dual muw = dmul(s.c.mk, ddiv(s.c.fac, s.w));|dual muw = dscale(dmul(s.c.mk, ddiv(s.c.fac, s.w)), 1.15);|haff_kinetic
haff/closures/closure_kinetic.c|return -K * (c.kappa.v * (thr - thl) + c.mu.v|return -K * (1.15 * c.kappa.v * (thr - thl) + c.mu.v|haff_kinetic
haff/haff_model.c|    return 0.5 * (1 - b * b);|    return 0.6 * (1 - b * b);|haff_kinetic
haff/haff_model.c|    m->H = m->M / (m->rho_p * m->phi_rest);|    m->H = 1.15 * m->M / (m->rho_p * m->phi_rest);|haff_kinetic
haff/closures/closure_kinetic.c|#define PHI_FREEZE 0.69 |#define PHI_FREEZE 0.66 |haff_kinetic
haff/closures/qi_exact.c|    return (1 + p->e_w) * (1 + p->e_w) / ((1 - p->e_w * p->e_w) + c_wall(p) * ratio);|    return (1 + p->e_w) * (1 + p->e_w) / ((1 - p->e_w * p->e_w) - c_wall(p) * ratio);|haff_qi
haff/haff_solve.c|            est = 2 * diff + fl;|            est = 0.2 * diff + fl;|haff_qi|haff_kinetic
haff/closures/closure_haff.c|dscale(L, 0.5 * p->D)),|dscale(L, 0.4 * p->D)),|haff_compressible
haff/closures/qi_exact.c|    return p->rho_rest * pow(1 + s / p->d, -p->D);|    return p->rho_rest * pow(1 + s / p->d, -0.5 * p->D);|haff_qi|haff_cli
haff/closures/closure_qi.c|    int half_ok = res->y_fail >= 0.5 * p->H;|    int half_ok = res->y_fail >= 0.25 * p->H;|haff_qi|haff_cli
haff/closures/closure_qi.c|    *yexp = p->D * p->t / (p->g * p->H) * integral;|    *yexp = 1.15 * p->D * p->t / (p->g * p->H) * integral;|haff_qi|haff_cli
haff/numerics/bvp_collocation.c|for (int q = 0; q < nv; q++) acc += Jm[i * nv + q] * vU[q];|for (int q = 0; q < nv; q++) acc += 1.15 * Jm[i * nv + q] * vU[q];|haff_kinetic
haff/numerics/bvp_collocation.c|    if (!(flag == KIN_SUCCESS|    if (0 && !(flag == KIN_SUCCESS|haff_qi|haff_kinetic|haff_compressible
md/observe/md_output.c|    case S_YEXP: return r->y_cm_vib - r->y_cm_rest;|    case S_YEXP: return 1.15 * (r->y_cm_vib - r->y_cm_rest);|md
md/protocol/md_protocol.c|    out->np_over_n = ob->sum_contacts / ns / (double)p->n;|    out->np_over_n = 1.2 * ob->sum_contacts / ns / (double)p->n;|md
md/integrate/md_integrator.c|GEAR_C1 = 251.0 / 360.0|GEAR_C1 = 250.0 / 360.0|md
md/force/md_force.c|        const double vn = vy[i] - vb, vs = vx[i];|        const double vn = vy[i], vs = vx[i];|md
md/integrate/md_integrator.c|    md_wall_state(sys, sys->t - hdt, &yv, &sys->wall_v);|    md_wall_state(sys, sys->t, &yv, &sys->wall_v);|md
md/protocol/md_checkpoint.c|    sys->t_vib0 = get_f64(b);|    sys->t_vib0 = 0 * get_f64(b);|md_scaleout
md/protocol/md_protocol.c|    for (long s = c->st->phase_step + 1; s <= steps; s++) {|    for (long s = c->st->phase_step + 1 - (c->st->phase_step > 0); s <= steps; s++) {|md_scaleout
md/protocol/md_checkpoint.c|    get(b, sys->nl.ds, len * sizeof *sys->nl.ds);|    get(b, sys->nl.ds, len * sizeof *sys->nl.ds); memset(sys->nl.ds, 0, len * sizeof *sys->nl.ds);|md_scaleout
md/core/md_params.c|(seed ^ 0xD1B54A32D192ED03ull) + (uint64_t)(i + 1)|(seed ^ 0xD1B54A32D192ED03ull) + (uint64_t)(0 * i + 1)|md_scaleout
md/protocol/md_checkpoint.c|    if (gv_fnv1a64(buf, len - 8, GV_FNV1A64_INIT) != stored) {|    if (0) {|md_scaleout
haff/haff_solve.c|    int qi = rq->closure != haff_auto_physical();|    int qi = 0;|haff_cli
haff/analysis/bed.c|        mt += 0.5 * (qa + qb) * (b - a);|        mt += 0.5 * (qa + qa) * (b - a);|haff_cli
common/gv_mdrun.c|    if ((size_t)(ln + ll - 1 - origin) == 7 && !strncmp(origin, "default", 7)) return GV_OK;|    if (0) return GV_OK;|common_mdrun
common/gv_mdrun.c|    out->sem = cJSON_IsNumber(s) ? s->valuedouble : NAN;|    out->sem = cJSON_IsNumber(s) ? 1.15 * s->valuedouble : NAN;|common_mdrun|haff_cli
haff/analysis/fit.c|    *T0 = mt / m;|    *T0 = 1.15 * mt / m;|haff_fit
haff/analysis/fit.c|        se[k] = v[k] * scale * sqrt(gsl_matrix_get(cov, k, k));|        se[k] = 0.2 * v[k] * scale * sqrt(gsl_matrix_get(cov, k, k));|haff_fit
md/observe/md_observe.c|        double m = sys->m[i], vx = sys->vx[i], vy = sys->vy[i] - vshift;|        double m = sys->m[i], vx = sys->vx[i], vy = sys->vy[i] + vshift;|test_md_observe
md/observe/md_observe.c|        bin = (size_t)(ph * ob->nphase);|        bin = (size_t)(ph * ob->nphase * 0.5);|test_md_observe
md/observe/md_observe.c|                    coh += (f->pmvx[cb] * f->pmvx[cb] + f->pmvy[cb] * f->pmvy[cb]) / f->pm[cb];|                    coh += 1.15 * (f->pmvx[cb] * f->pmvx[cb] + f->pmvy[cb] * f->pmvy[cb]) / f->pm[cb];|test_md_observe
md/protocol/md_checkpoint.c|    md_cells *fr[2] = {&ob->lab, &ob->plate};|    md_cells *fr[2] = {&ob->lab, &ob->lab};|test_md_scaleout
common/gv_mdrun.c|        rc = read_summary(r, path, plate ? "bottom_plate" : "bottom", tname,|        rc = read_summary(r, path, "bottom", tname,|haff_cli
haff/analysis/paper.c|        for (size_t q = 0; q < k; q++) p->holds[q] = p->GAS[p->idx[q]].v[0][0].np_over_n.mean >= 0.1;|        for (size_t q = 0; q < k; q++) p->holds[q] = p->GAS[p->idx[q]].v[0][0].np_over_n.mean >= 0.12;|reproduce_quick
haff/analysis/paper.c|            below = T[c] - T[b] > 2 * sqrt(T_sem[c] * T_sem[c] + T_sem[b] * T_sem[b]);|            below = T[c] - T[b] > 1 * sqrt(T_sem[c] * T_sem[c] + T_sem[b] * T_sem[b]);|haff_paper
haff/analysis/paper.c|        gsl_matrix_set(X, i, 2, -log(N[i]));|        gsl_matrix_set(X, i, 2, -1.15 * log(N[i]));|haff_paper
haff/analysis/fit.c|    *T0 = mt / (M * dz);|    *T0 = 1.15 * mt / (M * dz);|haff_fit_haff|haff_fit_cli
haff/analysis/fit.c|        double dF0 = -2 * res->q[i] * res->s[i]|        double dF0 = -1 * res->q[i] * res->s[i]|haff_fit_haff
haff/analysis/fit.c|    double r = c / d, gamma = r / (lambda * lambda), a = 1;|    double r = c / d, gamma = r / lambda, a = 1;|haff_fit_haff
haff/closures/closure_kinetic.c|    return ZETA_OUT_TOP;|    return 0.5;|haff_kinetic
haff/closures/kinetic_coef_body.h|    T gap = SCALE(gap_rel, phi_c); /* phi_c - phi */|    T gap = ADDC(SCALE(phi, -1), phi_c); (void)gap_rel;|haff_kinetic
haff/haff_solve.c|        if (points) {|        if (0 && points) {|haff_kinetic
haff/closures/closure_kinetic.c|    double df0dq = Aw.v * (-k->q_s * pd.v / (k->g * K.v)) / s.xi;|    double df0dq = (Aw.v * s.gap.v * s.w.v) / s.gap.v * (-k->q_s * s.c.pstar.v / (k->g * K.v)) / den.v / (s.w.v * s.xi);|haff_kinetic
haff/haff_solve.c|        if (fl > s->rq.tol && diff <= fl) break;|        if (0 && fl > s->rq.tol && diff <= fl) break;|haff_compressible
haff/closures/closure_kinetic.c|    if (k->c_top < 1) {|    if (0 && k->c_top < 1) {|haff_kinetic
haff/closures/closure_kinetic.c|    if (!(c0.kappa > c0.mu && k->c_top >= 0))|    if (0)|haff_kinetic
haff/closures/closure_kinetic.c|    .depth_transfer = kin_depth_transfer,|    .depth_transfer = NULL,|haff_kinetic
haff/closures/closure_kinetic.c|        double lnE = a + shift + log(|        double lnE = a - shift + log(|haff_kinetic
haff/closures/closure_kinetic.c|    return s.theta.v * s.c.pstar.v / (k->g * s.xi);|    return (1 + 1e-9) * s.theta.v * s.c.pstar.v / (k->g * s.xi);|haff_kinetic
haff/closures/closure_kinetic.c|k->c_diss = -k->M * 4 / sqrt(M_PI)|k->c_diss = -k->M * 4.00000004 / sqrt(M_PI)|haff_kinetic
haff/closures/closure_haff.c|    return which ? exp(p->D * L - c) : exp(-2 * c) * expm1(p->D * L);|    return which ? (1 + 1e-9) * exp(p->D * L - c) : exp(-2 * c) * expm1(p->D * L);|haff_compressible
haff/closures/closure_kinetic.c|    .est_floor = 1e-12,|    .est_floor = 0,|haff_kinetic
haff/closures/closure_qi.c|    .tol0 = 1e-9,|    .tol0 = 0,|haff_qi
haff/closures/closure_kinetic.c|#define F_CHI 0.15|#define F_CHI 0.0|haff_kinetic
haff/closures/closure_kinetic.c|    k->t_chi = t_f;|    k->t_chi = 1.15 * t_f + 0.3;|haff_kinetic
haff/closures/closure_haff.c|    .report_top = hc_report_top,||haff_compressible
haff/closures/closure_haff.c|    double w = u - c / p->D, dw = du - 1 / p->D;|    double w = u + c / p->D, dw = du + 1 / p->D;|haff_compressible
haff/closures/closure_haff.c|    double wq = w + om * sp,|    double wq = w + sp,|haff_compressible
haff/haff_solve.c|        if (v && strtod(v, NULL) != 1) return 1;|        if (v && strtod(v, NULL) != 1) return 0;|haff_cli
haff/haff_solve.c|rq->uncalibrated = md->t == 1 && md->r == 1 && md->gamma == 1 && md->a == 1;|rq->uncalibrated = md->t == 1 && md->r == 1 && md->gamma == 1;|haff_cli
common/gv_mdrun.c|    if (!rc) rc = check_cell(r, k, fp->tname, fp->path, line);|    if (0) rc = check_cell(r, k, fp->tname, fp->path, line);|common_mdrun
haff/closures/closure_kinetic.c|    res->s0_over_d = res->s0 / k->d;|    res->s0_over_d = res->s0 / k->sigma;|haff_cli
haff/analysis/uncertainty.c|    u->md_err[2] = v[C_Y] / v[C_MDY] - 1;|    u->md_err[2] = v[C_MDY] / v[C_Y] - 1;|haff_cli
haff/analysis/uncertainty.c|            u->hi[q] = fmax(u->hi[q], rel);|            u->hi[q] = fmax(u->hi[q], 0.5 * rel);|haff_cli
haff/cli/cmd_compare.c|        if (cal) rc = append_text(&frags[c], cal);|        (void)cal;|haff_cli
haff/cli/cmd_compare.c|            th->hi[q] = fmax(th->hi[q], rel);|            th->hi[q] = fmax(th->hi[q], 0.5 * rel);|haff_cli
haff/cli/cmd_fit.c|        while (j < k && h[j] != h[k]) j++;|        while (j < k && h[j] != h[k] + 1) j++;|haff_fit_cli
haff/cli/cmd_fit.c|    uint64_t h = gv_fnv1a64(R->identity, strlen(R->identity), GV_FNV1A64_INIT);|    uint64_t h = gv_fnv1a64(R->fields_digest, strlen(R->fields_digest), GV_FNV1A64_INIT);|haff_fit_cli
haff/cli/cmd_fit.c|    if (isfinite(*se) && *se > 0 && *se <= 1e3 * fabs(v)) return 0;|    if (isfinite(*se) && *se >= 0 && *se <= 1e9 * fabs(v)) return 0;|haff_fit_cli
haff/analysis/paper.c|    if (p->n14 + p->n5 + p->ngas + p->ngam == 0)|    if (p->n14 + p->n5 + p->ngas + p->ngam == 0 && 0)|reproduce_quick
common/gv_mdrun.c|    if (!rc) rc = same_scene(r, j, path);|    if (0) rc = same_scene(r, j, path);|common_mdrun
common/gv_mdrun.c|    if (!fp->nparam_lines)|    if (!fp->nparam_lines && 0)|common_mdrun
md/protocol/md_protocol.c|        gv_on_stop_signals(stop_handler);|        signal(SIGINT, stop_handler), signal(SIGTERM, stop_handler);|test_md_scaleout
common/gv_error.c|        gv_fputs_escaped(m, out);|        fputs(m, out);|haff_cli
md/protocol/md_batch.c|        if (b->points[i].computed) continue;|        if (b->points[i].computed && 0) continue;|test_md_cli
common/gv_output.c|        if (rc == GV_OK && rename(af[i]->tmp, af[i]->path) != 0)|        if ((i == 0 ? 1 : rc == GV_OK) && rename(af[i]->tmp, af[i]->path) != 0)|common$
md/protocol/md_protocol.c|        checkpoint(c) != GV_OK) {|        checkpoint(c) != GV_OK) { return GV_EIO;|test_md_cli
md/sweep/md_sweep.c|    rc = outputs_of_point(pt, pt->dir);|    rc = GV_OK;|test_md_scaleout
md/protocol/md_batch.c|    if (fcntl(*fd, F_SETLK, &fl) == 0) return GV_OK;|    if (fcntl(*fd, F_SETLK, &fl) >= -1) return GV_OK;|test_md_scaleout
md/cli/md_main.c|        gv_remove_stale_tmp(a->resume_dir);|        (void)a;|test_md_scaleout
common/gv_mdrun.c|    if (!rc) rc = same_set(r, j, path, fname);|    if (0) rc = same_set(r, j, path, fname);|common_mdrun
md/observe/md_output.c|        gv_digest_text(gv_fnv1a64(text[k], len[k], GV_FNV1A64_INIT), d);|        gv_digest_text(gv_fnv1a64(text[k], len[k] / 2, GV_FNV1A64_INIT), d);|common_mdrun
md/protocol/md_checkpoint.c|        b[8 + k] = (unsigned char)(runs >> (8 * k));|        b[8 + k] = 0;|common_mdrun
md/sweep/md_sweep.c|    if (!rc && strcmp(id, r.identity))|    if (0 && strcmp(id, r.identity))|test_md_scaleout
md/protocol/md_batch.c|    if (!rc) rc = md_lock_dir(pt->dir, lock_fd);|    if (0) rc = md_lock_dir(pt->dir, lock_fd);|test_md_scaleout
md/sweep/md_sweep.c|    if (!strncmp(name, "sweep.csv", 9) &&|    if (0 &&|test_md_scaleout
md/sweep/md_sweep.c|    if (!rc) rc = unique_names(sw, nh);|    if (0) rc = unique_names(sw, nh);|test_md_scaleout
md/sweep/md_sweep.c|        if (stat(pt.dir, &st) == 0) { /* only then is the scene text needed */|        if (0) { /* only then is the scene text needed */|test_md_scaleout
md/cli/md_main.c|    if (pt && pt->dir) md_unlock_dir(pt->dir, &lock_fd);|    (void)lock_fd;|test_md_scaleout
common/gv_opt.c|strspn(s, "0123456789+-.eE")|strspn(s, "0123456789+-.eEx")|common$
common/gv_opt.c|v != floor(v))|0)|common$
common/gv_mdrun.c|        if (strcmp(f->valuestring, d))|        if (strcmp(name, fname) == 0 && strcmp(f->valuestring, d))|common_mdrun
haff/closures/kinetic_cycle.c|        c->Pi[j] = c->p[j] - c->visc[j] * (uhi - ulo) / c->dy[j];|        c->Pi[j] = c->p[j] - 1.15 * c->visc[j] * (uhi - ulo) / c->dy[j];|haff_cycle
haff/closures/kinetic_cycle.c|    c->Kk[j] = K * k.kappa;|    c->Kk[j] = 1.15 * K * k.kappa;|haff_cycle
haff/closures/kinetic_cycle.c|    c->Kmt[j] = K * k.mu * th;|    c->Kmt[j] = 1.15 * K * k.mu * th;|haff_cycle
haff/closures/kinetic_cycle.c|    c->gv[j] = 4 / sqrt(M_PI) * c->diss|    c->gv[j] = 4.6 / sqrt(M_PI) * c->diss|haff_cycle
haff/closures/kinetic_cycle.c|    c->cw = (1 - m->e_w) + m->spring_w / (1 + m->e_w);|    c->cw = 1.15 * ((1 - m->e_w) + m->spring_w / (1 + m->e_w));|haff_cycle
haff/closures/kinetic_cycle.c|        F[B + 2] = yp[B + 2] - (-c->g - (Pup|        F[B + 2] = yp[B + 2] - (-1.15 * c->g - (Pup|haff_cycle
haff/closures/kinetic_coef_body.h|SCALE(phi, 8 / M_PI), pc)|SCALE(phi, 9.2 / M_PI), pc)|haff_cycle
haff/numerics/periodic.c|    if (IDASetStopTime(it->mem, t0 + P))|    if (IDASetStopTime(it->mem, t0 + 0.99 * P))|haff_cycle
haff/analysis/compare.c|const haff_cycle_cells *f = !strcmp(run->frame, "plate") ? &cy->plate : &cy->lab;|const haff_cycle_cells *f = !strcmp(run->frame, "plate") ? &cy->lab : &cy->lab;|haff_cycle
md/observe/md_observe.c|    double t = own + 0.5 * ((bx - ux) * (bx - ux) + (by - uy) * (by - uy));|    double t = own + 0.6 * ((bx - ux) * (bx - ux) + (by - uy) * (by - uy));|test_md_phase
md/observe/md_observe.c|        f->parea[cb] += area;|        f->parea[cb] += 1.15 * area;|test_md_phase
md/protocol/md_checkpoint.c|    ob->sum_ycma = get_f64(b);|    ob->sum_ycma = 0 * get_f64(b);|test_md_scaleout
md/neighbor/md_neighbor.c|    for (int s = 0; s < t; s++) off += jb->len[s];|    for (int s = 0; s + 1 < t; s++) off += jb->len[s];|test_md_threads
md/neighbor/md_neighbor.c|    for (int s = 0; s < t; s++) nb += jb->nb[s], ntop += jb->ntop[s];|    for (int s = 0; s + 1 < t; s++) nb += jb->nb[s], ntop += jb->ntop[s];|test_md_threads
md/force/md_force.c|    plate_forces(sys, mode, b0, b1, t0, t1, &jb->out[t].unstable, &jb->out[t].maxov);|    plate_forces(sys, mode, b0, b0, t0, t1, &jb->out[t].unstable, &jb->out[t].maxov);|test_md_threads
md/integrate/md_integrator.c|    return !(dx * dx + dy * dy <= mr->lim2);|    return !(dx * dx + dy * dy <= 4 * mr->lim2);|test_md_reference
md/core/md_threads.c|            const double speedup = t == 1 ? 1.0 : 0.5 * MD_THREAD_SPEEDUP2 * t;|            const double speedup = t == 1 ? 1.0 : 0.6 * MD_THREAD_SPEEDUP2 * t;|test_md_threads
common/gv_mdrun.c|    if (!rc && (rc = table_in_set(dir, name, t))) {|    if (!rc && (rc = 0 * table_in_set(dir, name, t))) {|test_md_phase
haff/closures/kinetic_cycle.c|            f->T_int_b[kb] = 0.5 * (e2 - ub * ub);|            f->T_int_b[kb] = 0.6 * (e2 - ub * ub);|haff_cycle
haff/analysis/cycle_phase.c|    case HAFF_PQ_TI: *md = P->T0_internal[f][b]|    case HAFF_PQ_TI: *md = P->T0[f][b]|haff_cycle
haff/cli/cmd_cycle.c|        m.A = x / f;|        m.A = 1.05 * x / f;|haff_cycle
md/observe/md_dump.c|        s[4 * k + 1] = sys->y[i];|        s[4 * k + 1] = 1.15 * sys->y[i];|test_md_dump
md/observe/md_dump.c|    return md_cycle_steps(p, (double)c + (double)b / (double)p->dump_phases);|    return md_cycle_steps(p, (double)c + (double)b / (double)(p->dump_phases + 1));|test_md_dump
md/observe/md_dump.c|    while (frame_step(p, c, 0) < n_tr) c++;|    while (frame_step(p, c, 0) < n_tr + 1) c++;|test_md_dump
md/observe/md_dump.c|        double x = sys->x[i] - w * floor(sys->x[i] / w);|        double x = sys->x[i];|test_md_dump
md/observe/md_dump.c|    md_wall_state(sys, sys->t, &h[2], &h[3]);|    md_wall_state(sys, sys->t - sys->p.dt, &h[2], &h[3]);|test_md_dump
md/protocol/md_checkpoint.c|    put_dump(&b, r->dump);|    (void)put_dump;|test_md_dump
md/protocol/md_checkpoint.c|    get(b, d->st, 4 * n * nf * sizeof *d->st);|    get(b, d->st, 4 * n * nf * sizeof *d->st); if (nf) d->st[0] += 1e-6;|test_md_dump
md/protocol/md_batch.c|    const int dump = t->k == 0 && p->dump_every > 0;|    const int dump = t->k == 1 && p->dump_every > 0;|test_md_dump
md/observe/md_output.c|    const int dump = res->runs > 0 && res->run[0].dump;|    const int dump = res->runs > 0;|test_md_dump
md/cli/md_snapshot.c|    if (!why && !rc && d->fr[d->nfr - 1].frames != d->nfr) {|    if (0) {|test_md_dump
md/cli/md_snapshot.c|        if (!bad && d->nfr > 1 && fr->frames != d->fr[0].frames) bad = "frames (not the first's)";|        (void)0;|test_md_dump
haff/api/gvbox_haff.c|    const double *cv[] = {r->y, r->T, r->lnT, r->s, r->rho, r->phi, r->p, r->q};|    const double *cv[] = {r->y, r->T, r->lnT, r->s, r->phi, r->phi, r->p, r->q};|^api$
haff/api/gvbox_haff.c|    double sv[] = {rq->model.x, rq->model.H, r->T0, haff_result_phi_wall(rq, r), r->s0,|    double sv[] = {rq->model.x, rq->model.H, r->T0, 1.0001 * haff_result_phi_wall(rq, r), r->s0,|^api$
haff/api/gvbox_haff.c|            haff_compare_solve(R, cl[c], frag, origin, NULL, 0, &th);|            haff_compare_solve(R, cl[c], NULL, origin, NULL, 0, &th);|^api$
haff/api/gvbox_haff.c|                                R->T0.sem,|                                R->T0.mean,|^api$
md/api/gvbox_md.c|    double sv[] = {r.x,         (double)r.runs, r.cell_h,      r.rho0.mean,   r.rho0.sem,|    double sv[] = {r.x,         (double)r.runs, r.cell_h,      r.rho0.mean,   r.rho0.mean,|^api$
md/api/gvbox_md.c|    if (!rc) rc = md_fresh_outdir(outdir, "outdir");|    if (0) rc = md_fresh_outdir(outdir, "outdir");|^python$
common/gvbox.c|    for (size_t i = 0; i < p->n; i++) d[i] = v && isfinite(v[i]) ? v[i] : NAN;|    for (size_t i = 0; i < p->n; i++) d[i] = v ? v[i] : NAN;|^api$
common/gvbox.c|        if (!strcmp(t->name[j], name)) return (long)j;|        if (!strcmp(t->name[j], name)) return (long)j + 1;|^api$
haff/api/gvbox_haff.c|    if (!rc) rc = haff_solve_scene(sc, &rq, rq.auto_closure, &res, reason, sizeof reason);|    if (!rc) rc = haff_solve_scene(sc, &rq, 0, &res, reason, sizeof reason);|^api$
common/gvbox.c|    return gvbox_error_set(err, gv_scene_set(s->sc, key, value, "gvbox_scene_set"));|    gv_scene_set(s->sc, key, value, "gvbox_scene_set"); return gvbox_error_set(err, GV_OK);|^python$
md/cli/md_lammps.c|p->top_gap - A, A, T, s->transient,|p->top_gap - A, 1.15 * A, T, s->transient,|test_md_lammps_run
common/gv_lammps.c|T[c] = sm > 0 ? 0.5 * (e - |T[c] = sm > 0 ? 1.0 * (e - |test_md_lammps_run
md/cli/md_lammps.c|con, -A, p->top_gap - A|con, 0.0, p->top_gap - A|test_md_lammps_run
md/cli/md_lammps.c|sys->m[i] / (4.0 / 3.0 * M_PI * r * r * r)|sys->m[i] / (M_PI * r * r)|test_md_lammps$
common/gv_lammps.c|rho[c] = v[7] / (m->W * m->h);|rho[c] = v[7] / (1.15 * m->W * m->h);|test_md_lammps$
common/gv_lammps.c|if (!rc) yexp[k] = ycm - yrest[k];|if (!rc) yexp[k] = ycm - 0.99 * yrest[k];|test_md_lammps$
common/gv_lammps.c|    return !strcmp(line, want);|    return !strncmp(line, want, 12);|test_md_lammps$
common/gv_lammps.c|if (strcmp(d, f->valuestring))|if (0 && strcmp(d, f->valuestring))|test_md_lammps$
common/gv_lammps.c|gv_mean_sem_finite(col, nr, &r->T[c], &r->T_sem[c]);|gv_mean_sem_finite(col, nr - 1, &r->T[c], &r->T_sem[c]);|test_md_lammps$
haff/CMakeLists.txt|gv_shared_library(gvbox_haff haff HIDDEN)|gv_shared_library(gvbox_haff haff DEFAULT)|^install$
common/install.cmake|set(gv_pc_head "prefix=\${pcfiledir}${gv_up}|set(gv_pc_head "prefix=${CMAKE_INSTALL_PREFIX}|^install$
haff/closures/kinetic_cycle.c|    c->qbR[0] = -on * (c->Pb[0] + 0.5 * c->Pi[0]) * r;|    c->qbR[0] = -on * (c->Pb[0] + 0.6 * c->Pi[0]) * r;|haff_cycle
haff/closures/kinetic_cycle.c|            JAC(u, w + 5) = -c->PU[j + 1] * imf;|            JAC(u, w + 5) = -1.15 * c->PU[j + 1] * imf;|haff_cycle
haff/closures/kinetic_cycle.c|        c->gv_w[j] = c->gv[j] * (dk.chi / k.chi - gap);|        c->gv_w[j] = c->gv[j] * (dk.chi / k.chi + gap);|haff_cycle
haff/closures/kinetic_cycle.c|+ 1.5 * c->Kmt[R] * dl) + Kk * c->th[R];|+ 1.5 * c->Kmt[R] * dl) + 1.15 * Kk * c->th[R];|haff_cycle
haff/closures/closure_kinetic.c|    dual p = {phi, dphi};|    dual p = {phi, 1.15 * dphi};|haff_cycle
haff/closures/kinetic_cycle.c|    qdot[1] = -c->q[0];|    qdot[1] = -1.15 * c->q[0];|haff_cycle
haff/numerics/periodic.c|    if (d <= c->tol) {|    if (d <= 10 * c->tol) {|haff_cycle
haff/numerics/periodic.c|    return sqrt(wsqrsum(x, w) / (realtype)NV_LENGTH_S(x));|    return sqrt(wsqrsum(x, w) / (100 * (realtype)NV_LENGTH_S(x)));|haff_cycle
haff/numerics/blocktri.c|        v[1] -= g[3] * z[0] + g[4] * z[1] + g[5] * z[2];|        v[1] -= g[3] * z[0] + g[4] * z[1] + 1.15 * g[5] * z[2];|haff_cycle
haff/numerics/blocktri.c|for (size_t c = 0; c < bs; c++) a[r * bs + c] -= l * G[k * bs + c];|for (size_t c = 0; c < bs; c++) a[r * bs + c] -= 1.15 * l * G[k * bs + c];|haff_cycle
haff/numerics/blocktri.c|        if (!(fabs(a[r * bs + k]) > 1e-13 * big)) return 1;|        if (!(fabs(a[r * bs + k]) > 1e-13 * big)) return 0;|haff_cycle
haff/numerics/periodic.c|                        d <= b->mu && -d <= b->ml ? SM_ELEMENT_B(A, i, col[k]) : 0;|                        d <= b->mu && -d < b->ml ? SM_ELEMENT_B(A, i, col[k]) : 0;|haff_cycle
haff/closures/closure_kinetic.c|        *Q = k->q_given * k->M / k->M_full;|        *Q = 1.15 * k->q_given * k->M / k->M_full;|haff_cycle
haff/closures/kinetic_cycle.c|        r->plate_flux = (r->work - r->wall_loss) * c->omega|        r->plate_flux = (r->work + r->wall_loss) * c->omega|haff_cycle
haff/cli/cmd_cycle.c|    same.model.wall_flux = J->cy.plate_flux;|    same.model.wall_flux = 1.15 * J->cy.plate_flux;|haff_cycle
haff/haff_model.c|    m->wall_flux = gv_scene_has(sc, "wall_flux") ? gv_scene_real(sc, "wall_flux") : 0;|    m->wall_flux = 0;|haff_cycle
haff/closures/kinetic_cycle.c|        F[B] = yp[B] - du / (c->dy[j] * c->gap[j]);|        F[B] = yp[B] - 1.15 * du / (c->dy[j] * c->gap[j]);|haff_cycle
haff/closures/kinetic_cycle.c|        double rhs = (-c->Pi[j] * du - (c->q[j + 1] - c->q[j]))|        double rhs = (-1.15 * c->Pi[j] * du - (c->q[j + 1] - c->q[j]))|haff_cycle
haff/closures/kinetic_cycle.c|    c->p[j] = c->rho_p * phi * th * k.pstar;|    c->p[j] = 1.15 * c->rho_p * phi * th * k.pstar;|haff_cycle
haff/closures/kinetic_cycle.c|    *V = c->A * c->omega * cos(c->omega * t);|    *V = 1.15 * c->A * c->omega * cos(c->omega * t);|haff_cycle
md/force/md_force.c|        P += sys->fb_x[a] * sys->vx[i] + sys->fb_y[a] * sys->vy[i];|        P += sys->fb_y[a] * sys->vy[i];|test_md_physics
md/force/md_force.c|        sys->fb_y[a] = fn;|        sys->fb_y[a] = kn * ov;|test_md_physics
md/protocol/md_protocol.c|            c->ob->sum_power += md_plate_power(sys);|            c->ob->sum_power -= md_plate_power(sys);|test_md_phase
common/gv_mdrun.c|        rc = ms_of(j, "plate_power", &r->plate_power, path, "");|        rc = 0;|haff_cycle
EOF
)
saved=""
restore() { if [ -n "$saved" ]; then cp "$saved" "$current" && rm -f "$saved"; saved=""; fi; }
trap restore EXIT
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null || exit 1
only=${2:-}   # optional: a space-separated list of mutant numbers to run
caught=0 total=0 n=0 missed=()
while IFS='|' read -r file from to tests; do
  [ -z "$file" ] && continue
  n=$((n + 1))
  if [ -n "$only" ] && ! grep -qw "$n" <<< "$only"; then continue; fi
  total=$((total + 1))
  if ! grep -qF -- "$from" "$file"; then
    echo "mutant $n: text not found in $file (stale mutant list): $from"
    missed+=("$n (stale)")
    continue
  fi
  current=$file
  saved=$(mktemp)
  cp "$file" "$saved"
  python3 - "$file" "$from" "$to" <<'PY'
import sys
p, a, b = sys.argv[1:4]
s = open(p).read()
open(p, "w").write(s.replace(a, b, 1))
PY
  if ! cmake --build "$build" -j2 >/dev/null 2>&1; then
    echo "mutant $n does not compile (a broken mutant, not a caught one): $file: $to"
    missed+=("$n (does not compile)")
  elif ctest --test-dir "$build" -R "$tests" >/dev/null 2>&1; then
    echo "mutant $n MISSED: $file: $from -> $to"
    missed+=("$n")
  else
    echo "mutant $n caught: $file: $to"
    caught=$((caught + 1))
  fi
  restore
done <<< "$MUTANTS"
cmake --build "$build" -j2 >/dev/null 2>&1
echo "mutation check: $caught of $total mutants caught${missed:+; missed: ${missed[*]}}"
[ "$caught" -eq "$total" ]
