/* somac/io.h -- reading design files, "section.key=value" assignments and CSV
 * tables with units in the header.
 *
 * Ownership: somac_csv_read() allocates the table; free it with
 * somac_csv_free().  Strings returned by the somac_csv_* accessors belong to
 * the table.  somac_design_load() and somac_design_set() write only the
 * caller's design, all or nothing.  Threads: no shared state; distinct
 * designs and tables may be used from different threads.
 */
#ifndef SOMAC_IO_H
#define SOMAC_IO_H

#include <stddef.h>
#include "core.h"
#include "units.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Apply the INI design file at path onto d (sections [magnet], [spring],
 * [field], [lumen]).  Either every key is applied or d is left unchanged; a
 * failure message reads "path:line: section.key: problem". */
int somac_design_load(somac_design *d, const char *path, char *msg, size_t msglen);

/* Apply one "section.key=value" assignment onto d (all or nothing). */
int somac_design_set(somac_design *d, const char *assignment, char *msg,
                     size_t msglen);

/* The design keys, one per design-file key (and --set / --vary name), for
 * callers that list, label or sweep them.  The table is static: the strings
 * belong to the library and live as long as the program. */
typedef struct somac_key_info {
    const char *section, *name; /* "field", "strength" */
    somac_quantity quantity;
    const char *unit;           /* display unit ("mT"; "" for a count) */
    double scale;               /* SI value x scale = value in unit */
    double lo, hi;              /* valid range [SI]: (lo, hi], or (lo, hi) if hi_open */
    int hi_open;
    int real;                   /* 1 for one real value: the keys a sweep can vary */
} somac_key_info;

int somac_key_count(void);
/* Key i (0 .. somac_key_count() - 1) into *out; SOMAC_EINVAL outside. */
int somac_key_info_of(int i, somac_key_info *out);
/* Index of the key "section.key" (e.g. "field.strength"; also somac_axis.key),
 * or -1. */
int somac_key_index(const char *name);
/* The SI value of real key i in d; NaN for a count or list key or a bad i. */
double somac_key_value(const somac_design *d, int i);

/* ------------------------------------------------------------------------ */
/* CSV tables (units in the header: "gamma [deg]")                            */

typedef struct somac_csv somac_csv; /* opaque; free with somac_csv_free() */

/* Read a comma-separated file: one header row, then data rows; blank lines
 * and lines starting with '#' are skipped; cells are trimmed.  A row with the
 * wrong number of cells is an error naming the line.  Every reader (CSV,
 * measurements, pixels, cameras, catalogue, INI design files) accepts a
 * UTF-8 byte-order mark at the start and refuses a directory, NUL bytes
 * (naming the line) and files larger than its limit: */
#define SOMAC_CSV_MAX_BYTES (256u << 20)  /* CSV tables: 256 MiB */
#define SOMAC_INI_MAX_BYTES (1u << 20)    /* design files and cameras: 1 MiB */
int somac_csv_read(const char *path, somac_csv **out, char *msg, size_t msglen);
void somac_csv_free(somac_csv *c);
int somac_csv_rows(const somac_csv *c);
int somac_csv_cols(const somac_csv *c);
const char *somac_csv_header(const somac_csv *c, int col); /* name without unit */
const char *somac_csv_unit(const somac_csv *c, int col);   /* "" if none */
const char *somac_csv_cell(const somac_csv *c, int row, int col);
int somac_csv_line(const somac_csv *c, int row);           /* file line of a row */
/* Column whose name is name (case-sensitive), or -1. */
int somac_csv_find(const somac_csv *c, const char *name);
/* Cell as quantity q in SI, using the column's header unit; a failure
 * message reads "path:line: column 'name': problem". */
int somac_csv_number(const somac_csv *c, int row, int col, somac_quantity q,
                     double *v, char *msg, size_t msglen);

/* v as the shortest decimal that reads back as the same double (the first of
 * %.15g, %.16g, %.17g that strtod() turns back into v bit for bit): what the
 * CSV and JSON writers print.  Writes at most size bytes with the NUL (""
 * if it does not fit) and returns the length, as snprintf();
 * SOMAC_FORMAT_DOUBLE_MAX bytes always fit. */
#define SOMAC_FORMAT_DOUBLE_MAX 32
int somac_format_double(char *buf, size_t size, double v);
/* snprintf(buf, size, "%.*g", prec, v), the same text, without stdio for
 * 1 <= prec <= 17 and 1e-6 <= |v| < 2^53 (the CSV tables' %.10g). */
int somac_format_g(char *buf, size_t size, double v, int prec);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_IO_H */
