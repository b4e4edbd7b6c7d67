/* quadrature.c: see quadrature.h. */
#include "quadrature.h"

const double haff_gl8_x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                              0.9602898564975363};
const double haff_gl8_w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                              0.1012285362903763};

double haff_mesh_integral(const void *par, const haff_bvp *b, haff_interval_fn f)
{
    size_t n = haff_bvp_nodes(b);
    const double *mesh = haff_bvp_mesh(b);
    double acc = 0;
    for (size_t j = 0; j + 1 < n; j++) acc += f(par, b, mesh[j], mesh[j + 1]);
    return acc;
}
