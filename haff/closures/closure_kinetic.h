/* closure_kinetic.h: the kinetic closure: revised Enskog theory of smooth inelastic disks for
 * the steady vibrated bed, with every coefficient from md's contact parameters (nothing
 * fitted), on the mass coordinate with the free top's behaviour removed from the unknowns. Its
 * theory, formulation, plate and expansion: haff/README.md, Notes 14.2. The coefficients are
 * exposed here for the tests.
 */
#ifndef HAFF_KINETIC_H
#define HAFF_KINETIC_H

#include "haff_closure.h"

/* Transport coefficients at area fraction phi for restitution e (the pieces are exposed for
 * the tests). `dense` = 0 gives the dilute (Boltzmann) gas: chi = 1 and no collisional terms. */
typedef struct {
    double chi, dlnchi; /* contact value and d ln chi/d phi */
    double pstar;       /* P* = p/(rho_p phi theta) */
    double kappa, mu;   /* kappa*, mu* */
    double a2;          /* fourth cumulant of the homogeneous cooling state */
    double zeta_fac;    /* (1 - e^2) chi (1 + 3 a2/16), without the spring loss */
    double eta, lambda; /* shear and bulk viscosity eta*, lambda* in units of
                           eta_0 = (sqrt(pi)/8) rho_p sigma sqrt(theta) (haff/README.md,
                           Notes 14.5) */
} haff_kinetic_coef;

void haff_kinetic_coefficients(double phi, double e, double phi_c, int dense,
                               haff_kinetic_coef *c);
/* The same with the relative gap (phi_c - phi)/phi_c given exactly (the time-dependent model
 * carries it in its unknown, as the steady closure does). */
void haff_kinetic_coefficients_gap(double phi, double gap_rel, double e, double phi_c, int dense,
                                   haff_kinetic_coef *c);
/* The same and, in *dcoef, each coefficient's derivative along a direction in which phi changes
 * at the rate dphi and the relative gap at dgap (the time-dependent model's Jacobian: phi and
 * the gap as functions of its unknown). dcoef->a2 = 0; dcoef->dlnchi is the derivative of
 * d ln chi/d phi along the direction. */
void haff_kinetic_coefficients_dir(double phi, double dphi, double gap_rel, double dgap,
                                   double e, double phi_c, int dense, haff_kinetic_coef *c,
                                   haff_kinetic_coef *dcoef);

/* Energy flux into the gas per unit area and mass density of the wall gas: <...> above,
 * S(a0) = <(1 + e) a M_2 - (1 - e^2) M_3/2 - s M_1> over the phase with a = a0 cos(psi), and
 * <M_2>; nphase midpoints on [0, pi]. */
void haff_kinetic_wall_moments(double a0, double e, double s, int nphase, double *S, double *M2);

#endif
