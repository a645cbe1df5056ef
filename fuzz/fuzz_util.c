/* fuzz_util.c -- input as a file or a string, message checks (fuzz.h). */
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "fuzz.h"

void fuzz_fail(const char *file, int line, const char *what)
{
    fprintf(stderr, "%s:%d: fuzz contract broken: %s\n", file, line, what);
    abort();
}

const char *fuzz_file(const uint8_t *data, size_t size)
{
    static int fd = -1;
    static char path[64];
    if (fd < 0) {
        fd = memfd_create("somac-fuzz", MFD_CLOEXEC);
        if (fd < 0) {
            perror("fuzz: memfd_create");
            abort();
        }
        snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    }
    if (ftruncate(fd, 0) != 0) {
        perror("fuzz: ftruncate");
        abort();
    }
    for (size_t off = 0; off < size;) {
        ssize_t w = pwrite(fd, data + off, size - off, (off_t)off);
        if (w <= 0) {
            perror("fuzz: pwrite");
            abort();
        }
        off += (size_t)w;
    }
    return path;
}

char *fuzz_string(const uint8_t *data, size_t size)
{
    size_t n = strnlen((const char *)data, size);
    char *s = malloc(n + 1);
    if (!s)
        abort();
    memcpy(s, data, n);
    s[n] = '\0';
    return s;
}

void fuzz_msg_reset(char *msg, size_t n)
{
    memset(msg, 0x7f, n);
}

/* The reset pattern has no NUL, so a NUL within n proves the message was
 * written (the text itself may start with 0x7f: inputs are echoed). */
void fuzz_msg_check(const char *msg, size_t n)
{
    FUZZ_CHECK(memchr(msg, '\0', n) != NULL);
    FUZZ_CHECK(msg[0] != '\0');
    if (fuzz_strict("message"))
        for (const char *p = msg; *p; p++)
            FUZZ_CHECK((unsigned char)*p >= 0x20 && *p != 0x7f);
}

int fuzz_strict(const char *group)
{
    /* every group holds since the issue-8 fixes: on unless switched off
     * (SOMAC_FUZZ_STRICT=0) or narrowed to a list of groups */
    const char *e = getenv("SOMAC_FUZZ_STRICT");
    if (!e || !*e || !strcmp(e, "1") || !strcmp(e, "all"))
        return 1;
    if (!strcmp(e, "0"))
        return 0;
    size_t n = strlen(group);
    for (const char *p = e; (p = strstr(p, group)); p += n)
        if ((p == e || p[-1] == ',') && (p[n] == '\0' || p[n] == ','))
            return 1;
    return 0;
}
