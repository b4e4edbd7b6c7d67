/* md_lammps.h: `md lammps`, md's protocol on a scene as an input deck for LAMMPS's GRANULAR
 * package (md_lammps.c), and the driver that runs LAMMPS on it. The files a deck directory holds
 * and the reader of a finished LAMMPS run are described in common/gv_lammps.h. */
#ifndef MD_LAMMPS_H
#define MD_LAMMPS_H

#include "gv_output.h"
#include "md_params.h"

/* Write DIR/in.gvbox (the deck), DIR/data.run-K (md's grains of run K at md's start, K = 0 ..
 * runs-1) and DIR/lammps.json (the manifest: scene, identities, digests, cells, protocol) as
 * one set; DIR is created if needed. The outputs of an earlier LAMMPS run in DIR are removed
 * (they belong to the deck they were run with). GV_OK, GV_EINVAL, GV_ENOMEM or GV_EIO. */
int md_lammps_write(const md_params *p, const gv_provenance *pv, const char *dir);

/* Run `lmp` on the deck in DIR, once per run (lmp -in in.gvbox -var run K, working directory
 * DIR, log DIR/log-K.txt), at most `jobs` at a time; progress on stderr unless quiet. GV_OK, or
 * GV_EIO naming the run, LAMMPS's exit status and its log. */
int md_lammps_run(const md_params *p, const char *dir, const char *lmp, int jobs, int quiet);

/* The LAMMPS executable `lmp` names (a path, or a name looked up in PATH) into out[n]; GV_EINVAL
 * when there is none or it is not executable. */
int md_lammps_find(const char *lmp, char *out, size_t n);

#endif
