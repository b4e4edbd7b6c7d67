/* haff_asymptotics.h: `haff asymptotics`, the I0 Bessel asymptotics of the paper (Eq. (asymi))
 * tested against the exact I0, as a command. */
#ifndef HAFF_ASYMPTOTICS_H
#define HAFF_ASYMPTOTICS_H

/* `haff asymptotics [options]`; returns GV_OK or a gv error code (message recorded). */
int haff_asymptotics_main(int argc, char **argv);

#endif
