/* fuzz_cameras.c -- somac_cameras_read ("P1: 12 numbers", "P2: ...",
 * "unit: mm").  Contract: a success gives 24 finite numbers and a unit. */
#include <math.h>

#include "somac.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size);
    double P[24], unit = -1;
    char msg[FUZZ_MSG];
    fuzz_msg_reset(msg, sizeof msg);
    int rc = somac_cameras_read(path, P, &unit, msg, sizeof msg);
    FUZZ_CHECK(rc == SOMAC_OK || rc == SOMAC_EINVAL);
    if (rc) {
        fuzz_msg_check(msg, sizeof msg);
        return 0;
    }
    for (int i = 0; i < 24; i++)
        FUZZ_CHECK(isfinite(P[i]));
    FUZZ_CHECK(!isnan(unit));
    if (fuzz_strict("finite"))
        FUZZ_CHECK(isfinite(unit) && unit > 0);
    return 0;
}
