/* test_solve_fmt.c -- the shortest round-trip number printer (util/numfmt.c)
 * used by the output path: every double reads back bit for bit, over 10^6
 * random bit patterns (all exponents: subnormals, extremes, both signs) and
 * the edge values; the precision is the smallest of 15..17 that round-trips,
 * checked against an independent search over %.1g..%.17g. */
#include <check.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "testutil.h"
#include "util/util_impl.h"

static double from_bits(uint64_t u)
{
    double v;
    memcpy(&v, &u, sizeof v);
    return v;
}

/* v prints and reads back exactly; returns the significant digits used. */
static int round_trip(double v)
{
    char buf[SOMAC__FMT_DOUBLE_MAX];
    int len = somac__fmt_double(buf, sizeof buf, v);
    ck_assert_int_gt(len, 0);
    ck_assert_int_lt(len, SOMAC__FMT_DOUBLE_MAX);
    ck_assert_int_eq((int)strlen(buf), len);
    char *end;
    double back = strtod(buf, &end);
    ck_assert_msg(*end == '\0', "'%s' is not one number", buf);
    ck_assert_msg(memcmp(&back, &v, sizeof v) == 0, "%a printed as '%s' reads back as %a", v,
                  buf, back);
    int digits = 0, lead = 1;
    for (const char *c = buf; *c && *c != 'e'; c++) {
        if (*c >= '1' && *c <= '9')
            lead = 0;
        if (*c >= '0' && *c <= '9' && !lead)
            digits++;
    }
    return digits;
}

/* The least %.pg (p = 1..17) that reads back as v, by search. */
static int least_precision(double v)
{
    for (int p = 1; p <= 17; p++) {
        char buf[40];
        snprintf(buf, sizeof buf, "%.*g", p, v);
        double back = strtod(buf, NULL);
        if (memcmp(&back, &v, sizeof v) == 0)
            return p;
    }
    return 18;
}

START_TEST(edge_values)
{
    const double v[] = {0.0, -0.0, 1.0, -1.0, 0.1, 0.2, 0.3, 1.0 / 3.0, 2.0 / 3.0, 1e23, 9e15,
                        9007199254740993.0, DBL_MAX, -DBL_MAX, DBL_MIN, -DBL_MIN,
                        DBL_TRUE_MIN, -DBL_TRUE_MIN, nextafter(DBL_MIN, 0.0),
                        nextafter(1.0, 2.0), nextafter(1.0, 0.0), M_PI, 5e-324, 1e308,
                        4.35e-3, 0.0310907556646, 123456789012345.0};
    for (size_t i = 0; i < sizeof v / sizeof *v; i++)
        round_trip(v[i]);
    char buf[SOMAC__FMT_DOUBLE_MAX];
    somac__fmt_double(buf, sizeof buf, 0.1);
    ck_assert_str_eq(buf, "0.1");
    somac__fmt_double(buf, sizeof buf, 0.1 + 0.2);
    ck_assert_str_eq(buf, "0.30000000000000004");
    somac__fmt_double(buf, sizeof buf, -0.0);
    ck_assert_str_eq(buf, "-0");
    somac__fmt_double(buf, sizeof buf, 1e23);
    ck_assert_str_eq(buf, "1e+23");
    somac__fmt_double(buf, sizeof buf, HUGE_VAL);
    ck_assert_str_eq(buf, "inf");
    /* too small a buffer: the length, and nothing partial */
    ck_assert_int_eq(somac__fmt_double(buf, 3, 0.125), 5);
    ck_assert_str_eq(buf, "");
}
END_TEST

START_TEST(random_doubles)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 3);
    int n = 0;
    for (int k = 0; k < 1000000; k++) {
        uint64_t u = ((uint64_t)gsl_rng_get(r) << 32) ^ (uint64_t)gsl_rng_get(r);
        if (k % 4 == 1)
            u &= 0x800FFFFFFFFFFFFFull; /* subnormal (or zero) */
        else if (k % 4 == 2)
            u = (u & 0x800FFFFFFFFFFFFFull) | ((uint64_t)(k % 8 < 4 ? 1 : 2045) << 52);
        double v = from_bits(u);
        if (!isfinite(v))
            continue;
        int digits = round_trip(v);
        if (k % 100 == 0) { /* shortest of 15..17 */
            int p = least_precision(v);
            int want = p < 15 ? 15 : p;
            ck_assert_msg(digits <= want, "%a: %d digits, %%.%dg round-trips", v, digits, want);
        }
        n++;
    }
    gsl_rng_free(r);
    ck_assert_int_gt(n, 990000);
}
END_TEST

START_TEST(random_decimals)
{
    /* decimals of 1..15 digits print in the %.15g form */
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 4);
    for (int k = 0; k < 20000; k++) {
        int p = 1 + (int)gsl_rng_uniform_int(r, 15);
        char in[40], out[SOMAC__FMT_DOUBLE_MAX];
        double m = 1.0 + 9.0 * gsl_rng_uniform(r);
        int e = (int)gsl_rng_uniform_int(r, 600) - 300;
        snprintf(in, sizeof in, "%.*e", p - 1, m * pow(10.0, e));
        double v = strtod(in, NULL);
        if (!isnormal(v))
            continue;
        somac__fmt_double(out, sizeof out, v);
        snprintf(in, sizeof in, "%.15g", v); /* 15 digits suffice: that form */
        ck_assert_str_eq(out, in);
    }
    gsl_rng_free(r);
}
END_TEST

/* The exact-integer fast path (1e-6 <= |v| < 2^53) against the plain
 * snprintf()/strtod() search, string for string: 10^6 random significands
 * over the path's exponents and two beyond each end, the powers of two
 * (where the gap below is half the gap above), powers of ten and their
 * neighbours, and decimals of 15-17 digits. */
static void same_as_search(double v)
{
    char a[SOMAC__FMT_DOUBLE_MAX], b[SOMAC__FMT_DOUBLE_MAX];
    int la = somac__fmt_double(a, sizeof a, v), lb = somac__fmt_double_reference(b, sizeof b, v);
    ck_assert_msg(la == lb && !strcmp(a, b), "%a: '%s', search '%s'", v, a, b);
}

START_TEST(fast_path)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 5);
    for (int k = 0; k < 1000000; k++) {
        uint64_t u = ((uint64_t)gsl_rng_get(r) << 32) ^ (uint64_t)gsl_rng_get(r);
        uint64_t be = 1023 - 21 + gsl_rng_uniform_int(r, 76);
        u = (u & 0x800FFFFFFFFFFFFFull) | (be << 52);
        if (k % 16 == 0)
            u &= ~0xFFFFFFFFFFFFFull; /* a power of two */
        same_as_search(from_bits(u));
    }
    for (int e = -8; e <= 17; e++) {
        double p = strtod((char[8]){'1', 'e', (char)(e < 0 ? '-' : '+'),
                                    (char)('0' + (e < 0 ? -e : e) / 10),
                                    (char)('0' + (e < 0 ? -e : e) % 10), 0},
                          NULL);
        same_as_search(p);
        same_as_search(nextafter(p, 0.0));
        same_as_search(nextafter(p, HUGE_VAL));
        same_as_search(-p);
    }
    for (int k = 0; k < 200000; k++) {
        char in[40];
        int p = 15 + (int)gsl_rng_uniform_int(r, 3);
        int e = (int)gsl_rng_uniform_int(r, 24) - 7;
        snprintf(in, sizeof in, "%.*fe%d", p - 1, 1.0 + 9.0 * gsl_rng_uniform(r), e);
        same_as_search(strtod(in, NULL));
    }
    gsl_rng_free(r);
}
END_TEST

/* The fast path where rounding ties are common, against the search:
 * significands of few bits (their decimal expansions end in ...5, so the
 * 15-, 16- and 17-digit roundings fall on exact halves), integers plus one
 * half (a tie at 15 or 16 digits), dyadic fractions, over the path's whole
 * exponent range and both signs; and the zeros. */
START_TEST(fast_path_ties)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 6);
    same_as_search(0.0);
    same_as_search(-0.0);
    for (int k = 0; k < 200000; k++) {
        int bitsig = 1 + (int)gsl_rng_uniform_int(r, 24); /* significant bits */
        uint64_t top = ((uint64_t)gsl_rng_get(r) << 32 ^ gsl_rng_get(r)) >> (64 - bitsig);
        uint64_t frac = (top << (52 - bitsig + 1)) & 0xFFFFFFFFFFFFFull;
        uint64_t be = 1023 - 21 + gsl_rng_uniform_int(r, 76);
        same_as_search(from_bits(frac | be << 52 | (uint64_t)(k & 1) << 63));
    }
    for (int k = 0; k < 100000; k++) {
        /* N + 1/2 with N of 13..15 digits, and N / 2^t */
        int nd = 13 + (int)gsl_rng_uniform_int(r, 3);
        double N = floor(pow(10.0, nd - 1) * (1.0 + 9.0 * gsl_rng_uniform(r)));
        same_as_search(N + 0.5);
        same_as_search(-(N + 0.5));
        same_as_search(ldexp(N, -(int)gsl_rng_uniform_int(r, 70)));
    }
    gsl_rng_free(r);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("numfmt");
    TCase *tc = tcase_create("round_trip");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, edge_values);
    tcase_add_test(tc, random_doubles);
    tcase_add_test(tc, random_decimals);
    tcase_add_test(tc, fast_path);
    tcase_add_test(tc, fast_path_ties);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return test_run(suite());
}
