/* haff_compare.h: `haff compare` (haff_compare.c). */
#ifndef HAFF_COMPARE_H
#define HAFF_COMPARE_H

/* The command; argv[1] is "compare". Returns a gv_status (GV_OK, GV_EINVAL, ...). */
int haff_compare_main(int argc, char **argv);

/* `haff fit` (QI constants against md runs). */
int haff_fit_main(int argc, char **argv);

#endif
