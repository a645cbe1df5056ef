/* outdir.c -- see outdir.h. */
#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "outdir.h"

int outdir_begin(outdir *o, const char *dir)
{
    memset(o, 0, sizeof *o);
    if (strlen(dir) >= sizeof o->dir - 1 || !*dir) {
        cli_error("--out: directory name is empty or too long");
        return EXIT_USAGE;
    }
    strcpy(o->dir, dir);
    size_t n = strlen(o->dir);
    while (n > 1 && o->dir[n - 1] == '/')
        o->dir[--n] = '\0';
    struct stat st;
    if (stat(o->dir, &st) == 0 && !S_ISDIR(st.st_mode)) {
        cli_error("%s: exists and is not a directory", o->dir);
        return EXIT_INPUT;
    }
    snprintf(o->tmp, sizeof o->tmp, "%s.partial-XXXXXX", o->dir);
    if (!mkdtemp(o->tmp)) {
        cli_error("%s: cannot create a staging directory beside it: %s", o->dir,
                  strerror(errno));
        return EXIT_IO;
    }
    return EXIT_OK;
}

const char *outdir_path(outdir *o, const char *name, char *buf, size_t n)
{
    snprintf(buf, n, "%s/%s", o->tmp, name);
    return buf;
}

void outdir_error(outdir *o, const char *fmt, ...)
{
    o->failed = 1;
    if (o->reported)
        return;
    o->reported = 1;
    va_list ap;
    va_start(ap, fmt);
    fputs("somac: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

int outdir_add(outdir *o, const char *name)
{
    if (o->nfiles == OUTDIR_MAX_FILES || !(o->files[o->nfiles] = strdup(name))) {
        outdir_error(o, "%s: too many output files or out of memory", o->dir);
        return -1;
    }
    o->nfiles++;
    return 0;
}

FILE *outdir_open(outdir *o, const char *name)
{
    char path[1400];
    FILE *f = fopen(outdir_path(o, name, path, sizeof path), "w");
    if (!f) {
        outdir_error(o, "%s: cannot write: %s", path, strerror(errno));
        return NULL;
    }
    if (outdir_add(o, name)) {
        fclose(f);
        return NULL;
    }
    return f;
}

int outdir_close(outdir *o, FILE *f, const char *name)
{
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        outdir_error(o, "%s/%s: write error", o->dir, name);
        return -1;
    }
    return 0;
}

static void cleanup(outdir *o)
{
    char path[1400];
    for (int i = 0; i < o->nfiles; i++) {
        unlink(outdir_path(o, o->files[i], path, sizeof path));
        free(o->files[i]);
    }
    o->nfiles = 0;
    rmdir(o->tmp);
}

void outdir_abort(outdir *o)
{
    cleanup(o);
}

int outdir_commit(outdir *o)
{
    if (o->failed) {
        outdir_error(o, "%s: not written (an output step failed)", o->dir);
        outdir_abort(o);
        return EXIT_IO;
    }
    if (mkdir(o->dir, 0777) != 0 && errno != EEXIST) {
        cli_error("%s: cannot create: %s", o->dir, strerror(errno));
        outdir_abort(o);
        return EXIT_IO;
    }
    char from[1400], to[1400];
    for (int i = 0; i < o->nfiles; i++) {
        snprintf(to, sizeof to, "%s/%s", o->dir, o->files[i]);
        if (rename(outdir_path(o, o->files[i], from, sizeof from), to) != 0) {
            cli_error("%s: cannot move into place: %s", to, strerror(errno));
            outdir_abort(o);
            return EXIT_IO;
        }
        free(o->files[i]);
    }
    o->nfiles = 0;
    rmdir(o->tmp);
    return EXIT_OK;
}
