/* gvbox_impl.h: building the public interface's handles (gvbox.h), for the libraries that
 * implement it (common, haff, md). Not installed. */
#ifndef GVBOX_IMPL_H
#define GVBOX_IMPL_H

#include <stddef.h>

#include "gv_scene.h"
#include "gvbox.h"

/* The scene behind a handle. */
struct gvbox_scene {
    gv_scene *sc;
};

/* Fill *err (may be NULL) from a status and the calling thread's recorded message (gv_errmsg)
 * and return the status. GVBOX_OK clears it. */
int gvbox_error_set(gvbox_error *err, int code);

/* A new empty profile of n points (NULL when out of memory, recorded). */
gvbox_profile *gvbox_profile_new(size_t n);
/* Add a column (n values copied; NULL: n NANs), a scalar, a text attribute or a warning.
 * GV_OK or GV_ENOMEM (recorded). Names are copied. */
int gvbox_profile_add_column(gvbox_profile *p, const char *name, const double *v);
int gvbox_profile_add_scalar(gvbox_profile *p, const char *name, double v);
int gvbox_profile_add_text(gvbox_profile *p, const char *name, const char *v);
int gvbox_profile_add_warning(gvbox_profile *p, const char *w);

/* A new table with ncol columns named names[j], text columns where is_text[j] (NULL when out
 * of memory, recorded). */
gvbox_table *gvbox_table_new(size_t ncol, const char *const *names, const int *is_text);
/* Append a row: num[j] for number columns, text[j] for text ones (either array may be NULL
 * when no column of that kind exists; a NULL text is stored as ""). GV_OK or GV_ENOMEM. */
int gvbox_table_add_row(gvbox_table *t, const double *num, const char *const *text);

#endif
