/* fuzz_design_load.c -- somac_design_load on an INI design file.
 * Contract: either every key is applied and the result passes
 * somac_design_check, or the design is left unchanged. */
#include <string.h>

#include "somac.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size);
    somac_design d, before;
    somac_design_default(&d);
    before = d;
    char msg[FUZZ_MSG];
    fuzz_msg_reset(msg, sizeof msg);
    int rc = somac_design_load(&d, path, msg, sizeof msg);
    FUZZ_CHECK(rc == SOMAC_OK || rc == SOMAC_EINVAL);
    if (rc) {
        fuzz_msg_check(msg, sizeof msg);
        FUZZ_CHECK(memcmp(&d, &before, sizeof d) == 0);
    } else {
        FUZZ_CHECK(somac_design_check(&d, NULL, 0) == SOMAC_OK);
    }
    return 0;
}
