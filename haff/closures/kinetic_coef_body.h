/* kinetic_coef_body.h: the kinetic closure's coefficients (the contact value, the transport
 * coefficients, the viscosities), written once and included twice by closure_kinetic.c: with
 * T = dual (values and derivatives along one direction, for the Jacobians) and with T = double
 * (values alone: half the work, for the time-dependent model's residual). The macros T,
 * NAME, C_, ADD, SUB, MUL, SCALE, ADDC, DIV, EXP and VAL are the includer's; each operation's
 * value is the same double operation in both, so the two give the same values bit for bit.
 * Not a header of its own: no include guard, and it undefines those macros at its end.
 */

/* chi and d ln chi/d phi at phi (T in phi), diverging at phi_c (haff/README.md, Notes 14.2), with the
 * relative gap (phi_c - phi)/phi_c as its own argument (the same T direction): Torquato's
 * branch is a function of the gap alone, and computing the gap by subtraction would give chi a
 * relative error eps/gap. */
static void NAME(chi)(T phi, T gap_rel, double phi_c, T *chi, T *dlnchi)
{
    /* Henderson: chi_H = (1 - 7 phi/16)/(1 - phi)^2 */
    T one_m = ADDC(SCALE(phi, -1), 1), num = ADDC(SCALE(phi, -7.0 / 16), 1);
    T chiH = DIV(num, MUL(one_m, one_m));
    T dchiH = MUL(chiH, ADD(DIV(C_(-7.0 / 16), num), DIV(C_(2), one_m)));
    if (VAL(phi) < PHI_FREEZE - 37 * LOGISTIC_W) { /* the logistic weight is below 1e-16 */
        *chi = chiH;
        *dlnchi = DIV(dchiH, chiH);
        return;
    }
    /* Torquato: chi_T = chi_H(phi_f) (phi_c - phi_f)/(phi_c - phi) */
    double chif = (1 - 7 * PHI_FREEZE / 16) / ((1 - PHI_FREEZE) * (1 - PHI_FREEZE));
    T gap = SCALE(gap_rel, phi_c); /* phi_c - phi */
    T chiT = DIV(C_(chif * (phi_c - PHI_FREEZE)), gap);
    /* logistic weight s = 1/(1 + exp(-(phi - phi_f)/w)) */
    T ex = EXP(SCALE(ADDC(phi, -PHI_FREEZE), -1.0 / LOGISTIC_W));
    T s = DIV(C_(1), ADDC(ex, 1));
    T ds = SCALE(MUL(s, ADDC(SCALE(s, -1), 1)), 1.0 / LOGISTIC_W);
    T oms = ADDC(SCALE(s, -1), 1);
    *chi = ADD(MUL(oms, chiH), MUL(s, chiT));
    /* d ln chi/d phi = [oms chi_H' + s chi_T' + s' (chi_T - chi_H)]/chi, each term divided by
     * chi first: chi_T' = chi_T/(phi_c - phi) grows like gap^-2 and would overflow below a gap
     * of 1e-154 (a cold layer ~1300 grains deep), its ratio to chi like 1/gap only */
    T t1 = DIV(MUL(oms, dchiH), *chi);
    T t2 = DIV(MUL(s, DIV(chiT, *chi)), gap);
    T t3 = MUL(ds, DIV(SUB(chiT, chiH), *chi));
    *dlnchi = ADD(ADD(t1, t2), t3);
}

/* The coefficients as duals in phi. Garzo and Dufty (1999), first Sonine approximation, their
 * general-d expressions at d = 2 (zeta* and nu_kappa* in units of nu_0 = n T/eta_0 include
 * chi):
 *   zeta*    = (1/2) chi (1 - e^2)(1 + 3 a2/16)                     [(d+2)/(4d) at d = 2]
 *   nu_k*    = ((1 + e) chi/2) [1/2 + 15 (1 - e)/8 + (7 - 3e) a2/256]
 *   kappa_k* = (1/2) [1 + 2 a2 + (3/8) phi chi (1 + e)^2 (2e - 1 + a2 (1 + e))] / (nu_k* - 2 zeta*)
 *   kappa*   = kappa_k* [1 + (3/4) phi chi (1 + e)] + (2/pi) phi^2 chi (1 + e)(1 + 7 a2/16)
 *   mu_k*    = 2 [(1 + phi chi') zeta* kappa_k* + a2/2
 *                 + (3/8) phi chi (1 + e)(1 + phi chi'/2)(e (e - 1) + (a2/6)(14 - 3e + 3e^2))]
 *              / (2 nu_k* - 3 zeta*)
 *   mu*      = mu_k* [1 + (3/4) phi chi (1 + e)]
 * with chi' = d ln chi/d phi. The normalisation (kappa_0 m = (sqrt(pi)/2) rho_p sigma sqrt(theta),
 * the dilute elastic first-Sonine conductivity of disks) is the prefactor in closure_kinetic.h.
 * Limits tested in tests/haff/test_kinetic.c: phi -> 0 at e = 0.9 gives kappa* = 1.0205,
 * mu* = 0.1625 (the dilute values of Brey, Dufty, Kim and Santos 1998 in two dimensions); e = 1
 * gives mu* = 0 and the Enskog disk conductivity kappa* = 1/chi + 3 phi + (9/4 + 4/pi) phi^2 chi. */
typedef struct {
    T chi, dlnchi, pstar, kappa, mu;
    T mk, fac; /* mu* = mu_k* fac: mu* grows like gap^-2, each factor like 1/gap (kin_rhs) */
} NAME(coef);

static void NAME(coef_eval)(T phi, T gap, double e, double phi_c, int dense, NAME(coef) *c)
{
    double a2 = a2_of(e), ope = 1 + e;
    if (dense) {
        NAME(chi)(phi, gap, phi_c, &c->chi, &c->dlnchi);
    } else {
        c->chi = C_(1);
        c->dlnchi = C_(0);
    }
    T pc = dense ? MUL(phi, c->chi) : C_(0); /* phi chi */
    T chi = c->chi;
    c->pstar = ADDC(SCALE(pc, ope), 1);
    T zeta = SCALE(chi, 0.5 * (1 - e * e) * (1 + 3 * a2 / 16));
    T nuk = SCALE(chi, 0.5 * ope * (0.5 + 15 * (1 - e) / 8 + (7 - 3 * e) * a2 / 256));
    T kk_num = ADDC(SCALE(pc, 0.375 * ope * ope * (2 * e - 1 + a2 * ope)), 1 + 2 * a2);
    T kk = DIV(SCALE(kk_num, 0.5), SUB(nuk, SCALE(zeta, 2)));
    T fac = ADDC(SCALE(pc, 0.75 * ope), 1);
    T kcoll = dense ? SCALE(MUL(phi, pc), 2 / M_PI * ope * (1 + 7 * a2 / 16)) : C_(0);
    c->kappa = ADD(MUL(kk, fac), kcoll);
    T phichi1 = dense ? ADDC(MUL(phi, c->dlnchi), 1) : C_(1);             /* 1 + phi chi' */
    T phichi2 = dense ? ADDC(SCALE(MUL(phi, c->dlnchi), 0.5), 1) : C_(1); /* 1 + phi chi'/2 */
    /* mu_k* with every term of its numerator (each up to ~chi^2) divided by the denominator
     * 2 nu_k* - 3 zeta* (~chi) first, so that nothing grows faster than 1/gap */
    double c3 = 0.375 * ope * (e * (e - 1) + a2 / 6 * (14 - 3 * e + 3 * e * e));
    T dm = SUB(SCALE(nuk, 2), SCALE(zeta, 3));
    T mk1 = MUL(MUL(phichi1, DIV(zeta, dm)), kk);
    T mk3 = SCALE(MUL(DIV(pc, dm), phichi2), c3);
    T mk = SCALE(ADD(ADD(mk1, DIV(C_(0.5 * a2), dm)), mk3), 2);
    c->mk = mk;
    c->fac = fac;
    c->mu = MUL(mk, fac);
}

/* Shear and bulk viscosity in units of eta_0 = (sqrt(pi)/8) rho_p sigma sqrt(theta) (the
 * dilute elastic shear viscosity of disks): Garzo and Dufty (1999), first Sonine
 * approximation, their general-d forms at d = 2 (haff/README.md, Notes 14.5):
 *   nu_eta*  = (3/8) chi (7/3 - e)(1 + e)(1 - a2/32)
 *   eta_k*   = [1 - (1 + e)(1 - 3e) phi chi/4] / (nu_eta* - zeta* / 2)
 *   lambda*  = (8/pi) phi^2 chi (1 + e)(1 - a2/16)
 *   eta*     = eta_k* [1 + (1 + e) phi chi/2] + lambda* / 2
 * with zeta* = (1/2) chi (1 - e^2)(1 + 3 a2/16) as for the conductivity. Limits (tested):
 * e = 1 gives Enskog's disks, eta* = 1/chi + 2 phi + (1 + 8/pi) phi^2 chi and
 * lambda* = (16/pi) phi^2 chi; phi -> 0 the dilute gas, eta* = 1/(nu_eta* - zeta* / 2). */
static void NAME(viscosity)(T phi, T chi, double e, int dense, T *eta, T *lambda)
{
    /* each product in the order of the formulas above: the values are those of plain doubles
     * bit for bit */
    double a2 = a2_of(e), ope = 1 + e;
    T pc = dense ? MUL(phi, chi) : C_(0);
    T zeta = SCALE(SCALE(SCALE(chi, 0.5), 1 - e * e), 1 + 3 * a2 / 16);
    T nueta = SCALE(SCALE(SCALE(SCALE(chi, 0.375), 7.0 / 3 - e), ope), 1 - a2 / 32);
    T num = ADDC(SCALE(SCALE(SCALE(pc, ope * (1 - 3 * e)), 0.25), -1), 1);
    T etak = DIV(num, SUB(nueta, SCALE(zeta, 0.5)));
    T gam = dense ? SCALE(SCALE(MUL(SCALE(phi, 8 / M_PI), pc), ope), 1 - a2 / 16) : C_(0);
    *eta = ADD(MUL(etak, ADDC(SCALE(SCALE(pc, ope), 0.5), 1)), SCALE(gam, 0.5));
    *lambda = gam;
}

#undef NAME
#undef T
#undef C_
#undef ADD
#undef SUB
#undef MUL
#undef SCALE
#undef ADDC
#undef DIV
#undef EXP
#undef VAL
