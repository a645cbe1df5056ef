/* test_format_g.c -- somac_format_g() (src/util/numfmt.c) is snprintf's
 * "%.*g", string for string: 10^6 random doubles at every precision 1..17
 * (two thirds in the fast range 1e-6..2^53, the rest over all exponents,
 * subnormals and both signs), exact ties at the rounding digit (half to
 * even), values that round up to the next power of ten, the range edges,
 * +-0, inf and NaN; and a short buffer as snprintf treats it. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "testutil.h"
#include "somac.h"

static double from_bits(uint64_t u)
{
    double v;
    memcpy(&v, &u, sizeof v);
    return v;
}

/* one value at one precision against snprintf; 1 if they agree */
static int same(double v, int prec)
{
    char ours[64], ref[64];
    int n = somac_format_g(ours, sizeof ours, v, prec);
    int m = snprintf(ref, sizeof ref, "%.*g", prec, v);
    if (n != m || strcmp(ours, ref)) {
        fprintf(stderr, "%a at %d: \"%s\" (%d), snprintf \"%s\" (%d)\n", v, prec, ours, n, ref,
                m);
        return 0;
    }
    return 1;
}

START_TEST(random_values)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 11);
    int bad = 0;
    for (int k = 0; k < 1000000 && bad < 10; k++) {
        uint64_t u = ((uint64_t)gsl_rng_get(r) << 32) ^ (uint64_t)gsl_rng_get(r);
        if (k % 3) /* the fast range */
            u = (u & 0x800FFFFFFFFFFFFFull) | ((uint64_t)(1003 + k % 73) << 52);
        double v = from_bits(u);
        bad += !same(v, 1 + k % 17);
        if (k % 7 == 0)
            bad += !same(v, 10); /* the tables' precision, more often */
    }
    ck_assert_int_eq(bad, 0);
    gsl_rng_free(r);
}
END_TEST

START_TEST(ties_and_edges)
{
    int bad = 0;
    /* exact ties at the last kept digit: n + 1/2 times a power of two is
     * exact in binary; at prec = the digits of n the half rounds to even */
    for (long long n = 1; n < 2000000; n += 7919)
        for (int e = -20; e <= 20; e += 4) {
            double v = ldexp((double)n + 0.5, e);
            int digits = (int)floor(log10((double)n)) + 1;
            for (int p = digits - 1; p <= digits + 1; p++)
                if (p >= 1 && p <= 17)
                    bad += !same(v, p) + !same(-v, p);
        }
    /* 9.999..95 and the like: rounding up to the next power of ten */
    for (int p = 1; p <= 17; p++)
        for (int e = -7; e <= 16; e++) {
            double v = (10.0 - 0.5 * pow(10.0, 1 - p)) * pow(10.0, e);
            bad += !same(v, p) + !same(nextafter(v, 0), p) + !same(nextafter(v, INFINITY), p);
        }
    /* the edges of the fast range and beyond */
    const double edge[] = {1e-6, nextafter(1e-6, 0), 1e-5, 9007199254740992.0,
                           nextafter(9007199254740992.0, 0), 1e16, 1e17, 0.0, -0.0, 1.0,
                           0.1, 2.0 / 3.0, 5e-324, 1.7976931348623157e308, INFINITY, -INFINITY,
                           NAN, 1e-4, 9.9999999995e-5, 123456789012.5};
    for (size_t i = 0; i < sizeof edge / sizeof edge[0]; i++)
        for (int p = 0; p <= 20; p++)
            bad += !same(edge[i], p) + !same(-edge[i], p);
    ck_assert_int_eq(bad, 0);
}
END_TEST

START_TEST(short_buffer)
{
    char b[4] = "xyz";
    ck_assert_int_eq(somac_format_g(b, sizeof b, 3.14159, 10), 7); /* what it needs */
    ck_assert_str_eq(b, "");
    ck_assert_int_eq(somac_format_g(b, sizeof b, 2.5, 10), 3);
    ck_assert_str_eq(b, "2.5");
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("format_g");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, random_values);
    tcase_add_test(tc, ties_and_edges);
    tcase_add_test(tc, short_buffer);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return test_run(suite());
}
