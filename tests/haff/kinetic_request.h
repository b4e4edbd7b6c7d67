/* kinetic_request.h: a kinetic-closure request from the shared scene schema, for the tests of
 * the kinetic closure and of the cycle (test_kinetic.c, test_cycle.c). Header-only. */
#ifndef HAFF_TEST_KINETIC_REQUEST_H
#define HAFF_TEST_KINETIC_REQUEST_H

#include <string.h>

#include "gv_error.h"
#include "gv_scene.h"
#include "haff_solve.h"

/* The scene defaults plus "key=value" settings (NULL-ended), closure kinetic, method bvp,
 * tol 1e-8, 6 stages. GV_OK or the scene's error. */
static inline int kin_request(haff_request *rq, const char *const *sets)
{
    gv_scene *sc = haff_scene_alloc();
    if (!sc) return GV_ENOMEM;
    int rc = gv_scene_set(sc, "closure", "kinetic", "test");
    for (int i = 0; !rc && sets && sets[i]; i++) rc = gv_scene_set_kv(sc, sets[i], "test");
    memset(rq, 0, sizeof *rq);
    rq->closure = &haff_closure_kinetic;
    if (!rc) rc = haff_model_from_scene(sc, HAFF_NEEDS_GRAINS, &rq->model);
    rq->method = HAFF_BVP;
    rq->tol = 1e-8;
    rq->stages = 6;
    gv_scene_free(sc);
    return rc;
}

#endif
