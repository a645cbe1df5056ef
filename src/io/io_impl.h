/* io_impl.h -- private to libsomac: the design keys (shared by the design
 * check, the design-file reader, --set, the sweep axes and the public key
 * metadata of somac/io.h), the text-file reader every reader uses, and the
 * range check of parsed quantities.  It brings util/util_impl.h (somac__msg)
 * to every reader.
 * Folders above io/ may include it, as may tests/ and bench/. */
#ifndef SOMAC_IO_IMPL_H
#define SOMAC_IO_IMPL_H

#include <math.h>
#include <stddef.h>

#include "util/util_impl.h"
#include "somac/core.h"
#include "somac/units.h"
#include "somac/io.h"

/* units.c: the range check of somac_parse_quantity() on an SI value v
 * (text, sanitised, names it in the message). */
int somac__check_magnitude(double v, somac_quantity q, const char *text, char *msg, size_t n);
/* "an" before a word that starts with a vowel ("an elastic modulus"), else
 * "a": the article of the messages built with "a %s". */
const char *somac__article(const char *word);
/* somac_parse_list() with separator sep; labels (NULL: "value K") name the
 * items in messages. */
int somac__list_parse(const char *text, somac_quantity q, char sep,
                      const char *const *labels, double *v, int max, int *count,
                      int *si_bare, char *msg, size_t n);

/* text.c: a whole text file into *buf (NUL-terminated, free()), for every
 * reader: refuses a directory ("is a directory"), a file over max bytes and
 * any NUL byte (naming path:line), and skips a UTF-8 byte-order mark.  what
 * names the file in messages ("design file"), or NULL. */
int somac__text_read(const char *path, const char *what, size_t max, char **buf,
                     size_t *len, char *msg, size_t n);
/* The next line of a buffer from somac__text_read() (its '\n' removed), or
 * NULL at the end; *cursor advances. */
char *somac__text_line(char **cursor);
/* The next line for inih's stream reader (ini_parse_stream): the line at
 * *cursor with its indentation dropped (inih would take an indented line for
 * a continuation) and "\n" restored, into str of num bytes; *line counts
 * lines.  NULL at the end, or with *too_long set when the line does not fit. */
char *somac__ini_line(char **cursor, int *line, char *str, int num, int *too_long);

/* keys.c: one entry per design-file key. */
typedef enum {
    SOMAC__KEY_REAL, SOMAC__KEY_COUNT, SOMAC__KEY_LIST,
    SOMAC__KEY_OPTREAL, /* as REAL, but 0 (the default) means unset ([source],
                           [gravity], [coilK], magnet.density); not sweepable */
    SOMAC__KEY_CHOICE, /* one word of `unit` ("a|b|c"), stored as its index (int) */
    SOMAC__KEY_PAIR,   /* "Y, Z" of quantity q into double[2] */
    SOMAC__KEY_TRIPLE, /* "X, Y, Z" of quantity q into double[3] */
    SOMAC__KEY_AIM     /* "tip" or "Y, Z" (or "X, Y, Z" with X = 0): int flag
                          at offset, double[2] at offset2 */
} somac__keytype;
/* OPTREAL keys may stay 0 (unset) in the generic check: the source spec is
 * checked as a whole by somac__source_spec_check(). */
typedef struct somac__key {
    const char *section, *name;
    somac__keytype type;
    somac_quantity q;
    size_t offset;      /* in somac_design */
    double lo, hi;      /* valid range (lo, hi], or (lo, hi) if hi_open [SI] */
    int hi_open;
    const char *unit;   /* unit for messages */
    double scale;       /* SI -> unit */
} somac__key;
extern const somac__key somac__keys[];
extern const int somac__nkeys;
/* Index of the key section.name, or -1. */
int somac__key_find(const char *section, const char *name);
/* Index of the key named "section.key" by text[0..len) (split at the first
 * '.'), or -1: the one splitter of design_set, sweep axes and reproduce. */
int somac__key_lookup(const char *text, size_t len);
/* Parse text into d for key k (range-checked, d changed only on success). */
int somac__key_set(somac_design *d, int k, const char *text, char *msg, size_t n);
/* The key whose "section.key" is nearest full (at most 3 edits), or -1. */
int somac__key_nearest(const char *full);
/* "section.key: unknown key (did you mean field.strength?)" for the
 * unknown key full (echoed sanitised); returns SOMAC_EINVAL. */
int somac__key_unknown(const char *full, char *msg, size_t n);
/* The source spec as a whole (keys.c): -1 if good, else the key to blame. */
int somac__source_spec_check(const somac_source_spec *sp, char *msg, size_t n);
/* As somac_design_check(), also giving the index of the offending key. */
int somac__design_check(const somac_design *d, int *key, char *msg, size_t n);

#endif
