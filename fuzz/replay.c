/* replay.c -- a main() for the fuzz harnesses without libFuzzer: feeds every
 * file named on the command line, and every file of every folder named (in
 * name order, hidden files skipped), to LLVMFuzzerTestOneInput.  ctest runs it
 * on fuzz/corpus/NAME and fuzz/regressions/NAME in the normal and the ASan
 * builds, so a crash once found stays fixed under gcc too.
 * Usage: fuzz_NAME_replay PATH...   (exit 0: every input ran; 2: bad usage) */
#define _GNU_SOURCE
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fuzz.h"

/* Harnesses that need no setup do not define it. */
__attribute__((weak)) int LLVMFuzzerInitialize(int *argc, char ***argv);

static int run_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        perror(path);
        return -1;
    }
    size_t cap = 4096, n = 0;
    unsigned char *buf = malloc(cap);
    for (size_t r; buf && (r = fread(buf + n, 1, cap - n, f)) > 0;) {
        n += r;
        if (n == cap) {
            unsigned char *b = realloc(buf, cap *= 2);
            if (!b)
                free(buf);
            buf = b;
        }
    }
    int err = ferror(f);
    fclose(f);
    if (!buf || err) {
        fprintf(stderr, "%s: cannot read\n", path);
        free(buf);
        return -1;
    }
    /* an exact-size copy, so a read past the input is caught by ASan */
    unsigned char *in = malloc(n ? n : 1);
    if (!in) {
        free(buf);
        return -1;
    }
    memcpy(in, buf, n);
    free(buf);
    fprintf(stderr, "replay: %s (%zu bytes)\n", path, n);
    LLVMFuzzerTestOneInput(in, n);
    free(in);
    return 0;
}

static int by_name(const struct dirent **a, const struct dirent **b)
{
    return strcmp((*a)->d_name, (*b)->d_name);
}

static int skip_hidden(const struct dirent *e)
{
    return e->d_name[0] != '.';
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s FILE|DIR...\n", argv[0]);
        return 2;
    }
    if (LLVMFuzzerInitialize)
        LLVMFuzzerInitialize(&argc, &argv);
    int count = 0;
    for (int a = 1; a < argc; a++) {
        struct stat st;
        if (stat(argv[a], &st)) {
            perror(argv[a]);
            return 2;
        }
        if (!S_ISDIR(st.st_mode)) {
            if (run_file(argv[a]))
                return 2;
            count++;
            continue;
        }
        struct dirent **list;
        int k = scandir(argv[a], &list, skip_hidden, by_name);
        if (k < 0) {
            perror(argv[a]);
            return 2;
        }
        int rc = 0;
        for (int i = 0; i < k; i++) {
            char path[4096];
            snprintf(path, sizeof path, "%s/%s", argv[a], list[i]->d_name);
            if (!rc && !stat(path, &st) && S_ISREG(st.st_mode)) {
                if (run_file(path))
                    rc = 2;
                count++;
            }
            free(list[i]);
        }
        free(list);
        if (rc)
            return rc;
    }
    fprintf(stderr, "replay: %d inputs, no failure\n", count);
    return 0;
}
