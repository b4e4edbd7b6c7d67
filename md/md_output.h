/* md_output.h: a point's output set and the printed summary (md_output.c). */
#ifndef MD_OUTPUT_H
#define MD_OUTPUT_H

#include <stdio.h>

#include "gv_output.h"
#include "md_observe.h"

/* ---- output (md_output.c) ---- */

/* The summary object (scalars as {mean, sem} over runs, the bottom cell, the profile, timing,
 * derived contact quantities and the provenance). NULL on allocation failure (GV_ENOMEM).
 * The caller owns it (cJSON_Delete). */
struct cJSON;
struct cJSON *md_summary_json(const md_result *res, const gv_provenance *pv);
/* The output set of a point, in directory `dir` (which exists): fields.csv (the profile
 * table, lab frame), fields_plate.csv (plate frame), summary.csv (one row of the scalars and
 * the bottom cell, for collecting scans; its last column, timing, is not reproducible) and
 * summary.json, committed as one set (gv_afile_commit_set: the previous set or the new one,
 * never a mix). Every file carries the run identity (md_run_identity); summary.json, the
 * manifest, also the FNV-1a digest of each of the other three files' bytes, which the
 * readers check (gv_mdrun.h), so a file of another run or a set half renamed is refused.
 * *json (may be NULL) receives summary.json's text (malloc'd). GV_OK, GV_ENOMEM or GV_EIO. */
int md_write_outputs(const md_result *res, const gv_provenance *pv, const char *dir, char **json);
/* The two tables printed to a stream, each with its provenance and identity line. */
void md_print_fields(FILE *f, const md_result *res, const gv_provenance *pv, md_frame frame);
void md_print_summary_csv(FILE *f, const md_result *res, const gv_provenance *pv);
/* Human-readable summary. */
void md_print_summary(FILE *out, const md_result *res);

#endif
