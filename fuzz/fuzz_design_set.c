/* fuzz_design_set.c -- somac_design_set ("section.key=value") on the default
 * design.  Contract: all or nothing. */
#include <stdlib.h>
#include <string.h>

#include "somac.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fuzz_string(data, size);
    somac_design d, before;
    somac_design_default(&d);
    before = d;
    char msg[FUZZ_MSG];
    fuzz_msg_reset(msg, sizeof msg);
    int rc = somac_design_set(&d, text, msg, sizeof msg);
    FUZZ_CHECK(rc == SOMAC_OK || rc == SOMAC_EINVAL);
    if (rc) {
        fuzz_msg_check(msg, sizeof msg);
        FUZZ_CHECK(memcmp(&d, &before, sizeof d) == 0); /* nothing applied */
    } else {
        FUZZ_CHECK(d.n_stiffness >= 0 && d.n_stiffness <= SOMAC_MAX_SEGMENTS);
        FUZZ_CHECK(d.segments >= 1 && d.segments <= SOMAC_MAX_SEGMENTS);
        /* a second application of the same assignment changes nothing */
        somac_design again = d;
        FUZZ_CHECK(somac_design_set(&again, text, NULL, 0) == SOMAC_OK);
        FUZZ_CHECK(memcmp(&d, &again, sizeof d) == 0);
    }
    free(text);
    return 0;
}
