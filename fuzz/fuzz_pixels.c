/* fuzz_pixels.c -- pixel files with u1, v1, u2, v2 columns
 * (data/example_pixels.csv), triangulated with the stereo pair of
 * data/example_cameras.txt, then register and validate. */
#include "fuzz_measure_common.h"

/* data/example_cameras.txt, world units mm */
static const double cameras[24] = {
    1588.079356, 0, 805.9801241, 289436.4179, 53.73200827, 1500, 537.3200827, 162807.9851,
    0.09950371902, 0, 0.9950371902, 301.4962686,
    1397.032215, 0, 1104.491281, 289436.4179, -53.73200827, 1500, 537.3200827, 162807.9851,
    -0.09950371902, 0, 0.9950371902, 301.4962686};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_measure_one(data, size, cameras, 1e-3);
}
