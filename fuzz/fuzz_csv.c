/* fuzz_csv.c -- somac_csv_read and the cell accessors.
 * Contract: a table read has unique, non-empty, trimmed column names, rows
 * on increasing file lines, and every cell converts or fails with a message. */
#include <ctype.h>
#include <string.h>

#include "somac.h"
#include "fuzz.h"

#define NKINDS 9
#define MAXROWS 64 /* cells converted per input, to keep executions fast */

static int trimmed(const char *s)
{
    size_t n = strlen(s);
    return !n || (!isspace((unsigned char)s[0]) && !isspace((unsigned char)s[n - 1]));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size);
    somac_csv *c = (somac_csv *)&c; /* must be reset to NULL on failure */
    char msg[FUZZ_MSG];
    fuzz_msg_reset(msg, sizeof msg);
    int rc = somac_csv_read(path, &c, msg, sizeof msg);
    FUZZ_CHECK(rc == SOMAC_OK || rc == SOMAC_EINVAL);
    if (rc) {
        fuzz_msg_check(msg, sizeof msg);
        FUZZ_CHECK(c == NULL);
        return 0;
    }
    int rows = somac_csv_rows(c), cols = somac_csv_cols(c);
    FUZZ_CHECK(rows >= 0 && cols >= 1 && cols <= 64);
    for (int j = 0; j < cols; j++) {
        const char *h = somac_csv_header(c, j), *u = somac_csv_unit(c, j);
        FUZZ_CHECK(h && *h && trimmed(h) && u && trimmed(u));
        FUZZ_CHECK(somac_csv_find(c, h) == j);
    }
    for (int i = 0; i < rows; i++) {
        FUZZ_CHECK(somac_csv_line(c, i) >= 2);
        if (i)
            FUZZ_CHECK(somac_csv_line(c, i) > somac_csv_line(c, i - 1));
        for (int j = 0; j < cols; j++) {
            const char *cell = somac_csv_cell(c, i, j);
            FUZZ_CHECK(cell && trimmed(cell) && !strchr(cell, ','));
            if (i >= MAXROWS)
                continue;
            double v;
            fuzz_msg_reset(msg, sizeof msg);
            int r = somac_csv_number(c, i, j, (somac_quantity)((i + j) % NKINDS), &v, msg,
                                     sizeof msg);
            FUZZ_CHECK(r == SOMAC_OK || r == SOMAC_EINVAL);
            if (r)
                fuzz_msg_check(msg, sizeof msg);
        }
    }
    somac_csv_free(c);
    return 0;
}
