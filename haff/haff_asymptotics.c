/* haff_asymptotics.c: `haff asymptotics` (placeholder until the command lands). */
#include "haff_asymptotics.h"
#include "gv_error.h"

int haff_asymptotics_main(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return GV_FAIL(GV_EINVAL, "haff asymptotics: not built yet");
}
