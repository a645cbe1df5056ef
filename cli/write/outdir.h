/* outdir.h -- an output directory written all at once: files go to a
 * temporary sibling directory and are moved into place only when every one
 * of them was written, so a failure leaves the target as it was. */
#ifndef SOMAC_OUTDIR_H
#define SOMAC_OUTDIR_H

#include <stdio.h>

#define OUTDIR_MAX_FILES 128

typedef struct {
    char dir[1024];   /* target */
    char tmp[1100];   /* staging directory */
    int nfiles;
    char *files[OUTDIR_MAX_FILES];
    int failed;
    int reported;     /* a message about the failure was printed */
} outdir;

int outdir_begin(outdir *o, const char *dir);
/* Open NAME for writing in the staging directory (NULL and a message on error). */
FILE *outdir_open(outdir *o, const char *name);
/* Close f; records a write error. */
int outdir_close(outdir *o, FILE *f, const char *name);
/* Path of NAME in the staging directory (for tools that write files). */
const char *outdir_path(outdir *o, const char *name, char *buf, size_t n);
int outdir_add(outdir *o, const char *name); /* a file a tool wrote */
/* Mark the output as failed; print the one-line reason (if none was yet). */
void outdir_error(outdir *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
int outdir_commit(outdir *o);  /* exit code */
void outdir_abort(outdir *o);

#endif
