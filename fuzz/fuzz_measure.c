/* fuzz_measure.c -- measurement files with x, y, z columns
 * (data/example_measurements.csv), then register and validate. */
#include "fuzz_measure_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_measure_one(data, size, NULL, 1.0);
}
