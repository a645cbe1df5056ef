/* fuzz_quantity.c -- somac_parse_quantity for every quantity kind.
 * Input: one byte choosing the kind ('0'..'8', else the byte mod 9), then the
 * text, e.g. "240 mT". */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "somac.h"
#include "fuzz.h"

#define NKINDS 9 /* SOMAC_Q_NUMBER .. SOMAC_Q_PIXEL */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    int kind = data[0] >= '0' && data[0] < '0' + NKINDS ? data[0] - '0' : data[0] % NKINDS;
    char *text = fuzz_string(data + 1, size - 1);
    char msg[FUZZ_MSG], tiny[3];
    double v = -1, v2 = -2, v3 = -3;
    fuzz_msg_reset(msg, sizeof msg);
    int rc = somac_parse_quantity(text, (somac_quantity)kind, &v, msg, sizeof msg);
    FUZZ_CHECK(rc == SOMAC_OK || rc == SOMAC_EINVAL);
    if (rc)
        fuzz_msg_check(msg, sizeof msg);
    else {
        FUZZ_CHECK(!isnan(v));
        if (fuzz_strict("finite"))
            FUZZ_CHECK(isfinite(v));
    }
    /* the answer does not depend on the message buffer */
    fuzz_msg_reset(tiny, sizeof tiny);
    int rc2 = somac_parse_quantity(text, (somac_quantity)kind, &v2, tiny, sizeof tiny);
    int rc3 = somac_parse_quantity(text, (somac_quantity)kind, &v3, NULL, 0);
    FUZZ_CHECK(rc2 == rc && rc3 == rc);
    if (rc) {
        FUZZ_CHECK(memchr(tiny, '\0', sizeof tiny) != NULL);
    } else {
        FUZZ_CHECK(memcmp(&v, &v2, sizeof v) == 0 && memcmp(&v, &v3, sizeof v) == 0);
    }
    free(text);
    return 0;
}
