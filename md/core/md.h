/* md.h: two-dimensional soft-disk molecular dynamics of a vibrated granular bed.
 *
 * Model (J. Lee, "Scaling behavior of granular particles in a vibrating box", Sec. 2):
 * disks of radius a_i and mass m_i, no rotation, periodic in x with width W, gravity -g in y,
 * a bottom plate at y_b(t) = A sin(2 pi f t) and a top plate at y_b(t) + top_gap.
 * Contact force on i from j, with r = R_i - R_j, n = r/|r|, s = n rotated clockwise by pi/2,
 * v = dr/dt and m_e = m_i m_j/(m_i + m_j) (walls: a_j = infinity, m_e = m_i, v includes the
 * wall velocity):
 *     F_n = k_n (a_i + a_j - |r|) - gamma_n m_e (v.n)                          paper Eq. (fn)
 *     F_s = -gamma_s m_e (v.s) - sign(ds) min(k_s |ds|, mu |F_n|)             paper Eq. (fs)
 * ds is the total tangential displacement accumulated while the contact lasts.
 *
 * The headers by role, all included here: md_params.h (validated parameters, contact laws and
 * integrators by name, seeds), md_system.h (particle state, Gear's history, neighbour lists,
 * threads), md_observe.h (cells, observer, results), md_run.h (protocol phases, stop
 * requests, checkpoints) and md_output.h (the output set). The code: md_params.c,
 * md_system.c, md_neighbor.c, md_force.c (contact laws), md_integrator.c, md_threads.c,
 * md_observe.c, md_protocol.c, md_checkpoint.c, md_output.c; md_batch.c and md_sweep.c run
 * many points, md_main.c is the command line. Units: CGS throughout.
 */
#ifndef MD_H
#define MD_H

#include "md_dump.h"
#include "md_observe.h"
#include "md_output.h"
#include "md_params.h"
#include "md_run.h"
#include "md_system.h"

#endif
