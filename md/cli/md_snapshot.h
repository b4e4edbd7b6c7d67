/* md_snapshot.h: `md snapshot`, pictures of md run's particle frames (md_snapshot.c). */
#ifndef MD_SNAPSHOT_H
#define MD_SNAPSHOT_H

/* md snapshot DUMP [-o FILE.png|FILE.gif] [--frame K] [--cycle] (argv[1] is "snapshot"):
 * GV_OK, GV_EINVAL (bad input, nothing written), GV_EIO or GV_ENOMEM. */
int md_snapshot_main(int argc, char **argv);

#endif
