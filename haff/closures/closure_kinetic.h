/* closure_kinetic.h: the kinetic closure: revised Enskog theory of smooth inelastic disks for the
 * steady vibrated bed, with every coefficient from md's contact parameters (nothing fitted).
 *
 * Theory (d = 2; theta = T is the temperature per unit mass, phi the area fraction, rho_p the
 * mass per particle area, sigma the diameter, e the pair restitution, chi the contact value):
 *   pressure      p = rho_p phi theta P*,  P* = 1 + (1 + e) phi chi
 *   dissipation   Gamma = (4/sqrt(pi)) [1 - e^2 + s_pp] chi (1 + 3 a2/16) rho_p phi^2 theta^(3/2)/sigma
 *   heat flux     q = -(sqrt(pi)/2) rho_p sigma sqrt(theta) [kappa* dtheta/dy + mu* (theta/phi) dphi/dy]
 * with kappa*(phi, e), mu*(phi, e) of Garzo and Dufty, Phys. Rev. E 59, 5895 (1999) in the
 * first Sonine approximation (their general-d forms at d = 2, written out in closure_kinetic.c),
 * a2(e) of van Noije and Ernst, Granular Matter 1, 57 (1998), and s_pp = (1 - beta^2)/2 the
 * loss of md's tangential spring (haff_model.h; 0 with spring_loss = off).
 * chi(phi): Henderson's (1 - 7 phi/16)/(1 - phi)^2 (Mol. Phys. 30, 971 (1975)) below freezing,
 * Torquato's chi_f (phi_c - phi_f)/(phi_c - phi) above it (Phys. Rev. E 51, 3170 (1995);
 * phi_f = 0.69), diverging at phi_c = phi_rest (the scene's rest packing, so that the theory's
 * bed at rest is md's rest pile), joined by the logistic weight of Luding's global equation of
 * state (Phys. Rev. E 63, 042201 (2001), width 0.0111) so that chi is smooth.
 *
 * Formulation on the mass coordinate zeta = m/M in [0, 1] (m = mass per width below the point,
 * M the total): hydrostatics gives p = g M (1 - zeta) exactly and dy/dzeta = M/rho; the
 * equation of state ties phi to (p, theta). Unknowns (c_top below):
 *   Y0 = u = ln(phi_c/phi - 1) + (1 + c_top) ln(1 - zeta),   Y1 = q / (M g sqrt(theta_s)),
 * so that phi = phi_c/(1 + e^u (1 - zeta)^-(1 + c_top)) lies in (0, phi_c) for any u and
 * theta = g M (1 - zeta)/(rho_p phi P*) is explicit; theta_s = <V^2> = 2 pi^2 x^2 (the mean
 * square plate velocity). The system for u is derived in closure_kinetic.c (kin_rhs) from the
 * heat-flux law and hydrostatics (w = d ln(phi P*)/d ln phi):
 *   d ln theta/dzeta = [ -q P* /(K g) + mu* /w ] / [ (kappa* - mu* /w) (1 - zeta) ],  K = (sqrt(pi)/2) rho_p sigma sqrt(theta)
 *   dq/dzeta = -M Gamma/rho.
 * At the free top phi -> 0 and y -> infinity: the mu* term makes d ln theta/dzeta ->
 * c_top/(1 - zeta) with c_top = mu*_0/(kappa*_0 - mu*_0) (dilute values), i.e. theta grows like
 * (1 - zeta)^(-c_top) (theta rises linearly with height in the dilute top). Subtracting that
 * in Y0 leaves a regular unknown; the top condition q = 0 is applied at 1 - zeta = 1e-12 (the
 * mass above it dissipates a fraction ~1e-22 of the input), and that mass's part of y_exp is
 * added in closed form (finite for c_top < 1, e_pp > 0.695; below, it diverges and y_exp
 * depends on the cut, with a warning). Below e_pp = 0.345, mu*_0 >= kappa*_0 and the closure
 * refuses the bed.
 *
 * Plate (y_w = A sin(2 pi f t), V = 2 pi A f cos(2 pi f t)), gas Maxwellian at theta_w next to
 * it, collisions at random phase (the paper's assumption): a particle meeting the plate with
 * relative speed u gains (1 + e_w) V u - (1 - e_w^2) u^2/2 per unit mass; the collision flux
 * density is rho_w f(V - u) u. With a = V/sqrt(theta) and M_n(a) = int_0^inf w^n phi(w - a) dw
 * (phi the standard normal density; M_0 = Phi(a), M_1 = a Phi + phi, M_2 = (1 + a^2) Phi + a phi,
 * M_3 = (a^3 + 3a) Phi + (a^2 + 2) phi, dM_n/da = n M_{n-1}), the energy flux into the bed is
 *   Q = rho_w theta^(3/2) < (1 + e_w) a M_2 - (1 - e_w^2) M_3/2 - s_w M_1 >_phase
 * (s_w: the tangential-spring loss at the wall), averaged exactly over the phase (midpoint rule
 * on 32 points; the integrand is analytic and periodic, so the rule converges exponentially
 * once the points resolve its variation near a = 0, a width 1/a0 in phase: measured, 32 points
 * reach 1e-13 up to a0 = 10, 4 a0 points (a power of two, up to 4096) beyond, where 32 would
 * err by 1e-6: frozen beds of the gas wall rate reach a0 = V0/sqrt(theta0) ~ 100). For small
 * a it reduces to
 * rho_w sqrt(theta/(2 pi)) [(1 + e_w)(1 + 3 e_w)/2 <V^2> - (1 - e_w^2) theta]. The wall density
 * rho_w (wall_rate):
 *   momentum: the time-averaged plate force equals the bed's weight, rho_w (1 + e_w) theta <M_2> = g M
 *             (then Q does not depend on the gas density at the wall);
 *   contact:  rho_w = p/theta at the wall (the contact theorem);
 *   gas:      rho_w = rho_p phi at the wall (freezes dense beds: kept for comparison).
 *
 * Expansion: integrating by parts, int y dm / M = y_wall + (1/g) int_0^1 theta P* dzeta, and at
 * rest (theta -> 0, phi -> phi_rest) this is y_wall + H/2 with H = M/(rho_p phi_rest), so
 * y_exp = (1/g) int_0^1 theta P* dzeta - H/2. y_wall = 0 (wall = plate, the plate's mean
 * position) or sigma/2 (wall = contact); it cancels in y_exp.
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
} haff_kinetic_coef;

void haff_kinetic_coefficients(double phi, double e, double phi_c, int dense,
                               haff_kinetic_coef *c);

/* Energy flux into the gas per unit area and mass density of the wall gas: <...> above,
 * S(a0) = <(1 + e) a M_2 - (1 - e^2) M_3/2 - s M_1> over the phase with a = a0 cos(psi), and
 * <M_2>; nphase midpoints on [0, pi]. */
void haff_kinetic_wall_moments(double a0, double e, double s, int nphase, double *S, double *M2);

#endif
