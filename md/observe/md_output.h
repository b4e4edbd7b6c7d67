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
 * the bottom cell, for collecting scans; its last column, timing, is not reproducible),
 * fields_phase.csv, phase.csv, fields_species.csv (species_classes > 1 only), dump.xyz
 * (run 0's particle frames, dump_every > 0 only) and summary.json, committed as one set (gv_afile_commit_set: the previous set or the new one,
 * never a mix). Every file carries the run identity (md_run_identity); summary.json, the
 * manifest, also the FNV-1a digest of each of the other files' bytes, which the
 * readers check (gv_mdrun.h), so a file of another run or a set half renamed is refused.
 * *json (may be NULL) receives summary.json's text (malloc'd). GV_OK, GV_ENOMEM or GV_EIO. */
int md_write_outputs(const md_result *res, const gv_provenance *pv, const char *dir, char **json);
/* The two tables printed to a stream, each with its provenance and identity line. */
void md_print_fields(FILE *f, const md_result *res, const gv_provenance *pv, md_frame frame);
void md_print_summary_csv(FILE *f, const md_result *res, const gv_provenance *pv);
/* The phase-resolved tables (md_output_phase.c): fields_phase.csv (per frame, phase bin and
 * cell), phase.csv (per frame and phase bin: the bottom cell and y_cm) and, with
 * species_classes > 1, fields_species.csv (per frame, class, bin and cell). */
void md_print_fields_phase(FILE *f, const md_result *res, const gv_provenance *pv);
void md_print_phase(FILE *f, const md_result *res, const gv_provenance *pv);
void md_print_fields_species(FILE *f, const md_result *res, const gv_provenance *pv);
/* The particle frames of run 0 as extended XYZ (md_dump.c; nothing when it has none). */
void md_print_dump(FILE *f, const md_result *res, const gv_provenance *pv);
/* Shared by the writers (md_output.c): the cells [*first, return) that held mass in any run
 * in `frame`; the '# run identity' line; ",v" with prec digits or "," when v is undefined. */
size_t md_out_used_cells(const md_result *res, md_frame frame, size_t *first);
void md_out_identity_line(FILE *f, const md_params *p);
void md_out_csv_num(FILE *f, double v, int prec);
/* Human-readable summary. */
void md_print_summary(FILE *out, const md_result *res);

#endif
