/* fuzz_axis.c -- the sweep ranges: somac_axis_parse ("section.key=FROM:TO:STEP")
 * and somac_gamma_axis_parse ("FROM:TO:STEP"), both on every input.
 * Contract: a parsed axis has 1..100000 finite values from FROM to TO, and
 * every value is a valid setting of its key. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "somac.h"
#include "fuzz.h"

static void check_axis(const somac_axis *ax)
{
    FUZZ_CHECK(ax->n >= 1 && ax->n <= 100000);
    FUZZ_CHECK(isfinite(ax->from) && isfinite(ax->to) && isfinite(ax->step));
    FUZZ_CHECK(ax->from <= ax->to && ax->step > 0);
    FUZZ_CHECK(memchr(ax->name, '\0', sizeof ax->name) != NULL);
    FUZZ_CHECK(somac_axis_value(ax, 0) == ax->from);
    FUZZ_CHECK(somac_axis_value(ax, ax->n - 1) == ax->to || ax->n == 1);
    /* n == 1 with TO snapped to within 1e-9 STEP of FROM: the one value is
     * FROM but ax->to (and the sweep's JSON "to") says TO (src/analysis/sweep.c) */
    if (fuzz_strict("range"))
        FUZZ_CHECK(ax->n > 1 || ax->to == ax->from);
    int probe[3] = {0, ax->n / 2, ax->n - 1};
    for (int i = 0; i < 3; i++) {
        double v = somac_axis_value(ax, probe[i]);
        FUZZ_CHECK(v >= ax->from && v <= ax->to);
        if (ax->key >= 0) { /* the sweep will set it */
            char set[128];
            snprintf(set, sizeof set, "%s=%.17g", ax->name, v);
            somac_design d;
            somac_design_default(&d);
            FUZZ_CHECK(somac_design_set(&d, set, NULL, 0) == SOMAC_OK);
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fuzz_string(data, size);
    char msg[FUZZ_MSG];
    somac_axis ax;
    fuzz_msg_reset(msg, sizeof msg);
    int rc = somac_axis_parse(text, &ax, msg, sizeof msg);
    FUZZ_CHECK(rc == SOMAC_OK || rc == SOMAC_EINVAL);
    if (rc)
        fuzz_msg_check(msg, sizeof msg);
    else {
        FUZZ_CHECK(ax.key >= 0);
        check_axis(&ax);
    }
    fuzz_msg_reset(msg, sizeof msg);
    rc = somac_gamma_axis_parse(text, &ax, msg, sizeof msg);
    FUZZ_CHECK(rc == SOMAC_OK || rc == SOMAC_EINVAL);
    if (rc)
        fuzz_msg_check(msg, sizeof msg);
    else {
        FUZZ_CHECK(ax.key == -1 && ax.from >= 0);
        check_axis(&ax);
    }
    free(text);
    return 0;
}
