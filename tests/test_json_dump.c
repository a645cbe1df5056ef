/* test_json_dump.c -- the CLI's JSON text (cli/json_dump.c): every real of a
 * tree of 10^5 random doubles (all exponents, both signs, subnormals) reads
 * back through jansson bit for bit and as a real; strings with quotes,
 * backslashes, control characters and UTF-8 read back unchanged; and a tree
 * without reals is byte for byte what json_dumps() writes with the same
 * indent (the layout every consumer already reads). */
#include <check.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>
#include <jansson.h>

#include "testutil.h"
#include "cli.h"

static double from_bits(uint64_t u)
{
    double v;
    memcpy(&v, &u, sizeof v);
    return v;
}

START_TEST(reals_round_trip)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 7);
    json_t *a = json_array();
    int n = 0;
    for (int k = 0; k < 100000; k++) {
        uint64_t u = ((uint64_t)gsl_rng_get(r) << 32) ^ (uint64_t)gsl_rng_get(r);
        if (k % 3 == 0) /* the printer's fast range, 1e-6..9e15 */
            u = (u & 0x800FFFFFFFFFFFFFull) | ((uint64_t)(1004 + k % 72) << 52);
        double v = from_bits(u);
        if (k < 6)
            v = (double[]){0.0, -0.0, 1.0, 40.0, 0.04, 1e300}[k];
        if (!isfinite(v))
            continue;
        json_array_append_new(a, json_real(v));
        n++;
    }
    json_t *root = json_pack("{s:o, s:f}", "values", a, "x", 0.1);
    char *text = cli_json_dumps(root, 1);
    ck_assert_ptr_nonnull(text);
    ck_assert_ptr_nonnull(strstr(text, "\"x\": 0.1\n"));
    ck_assert_ptr_nonnull(strstr(text, "\n  40.0,\n"));
    json_error_t e;
    json_t *back = json_loads(text, 0, &e);
    ck_assert_msg(back != NULL, "%s at line %d", e.text, e.line);
    json_t *b = json_object_get(back, "values");
    ck_assert_int_eq((int)json_array_size(b), n);
    for (int i = 0; i < n; i++) {
        json_t *x = json_array_get(a, (size_t)i), *y = json_array_get(b, (size_t)i);
        ck_assert_msg(json_is_real(y), "value %d did not read back as a real", i);
        double vx = json_real_value(x), vy = json_real_value(y);
        ck_assert_msg(memcmp(&vx, &vy, sizeof vx) == 0, "%a read back as %a", vx, vy);
    }
    free(text);
    json_decref(back);
    json_decref(root);
    gsl_rng_free(r);
}
END_TEST

START_TEST(layout_and_strings)
{
    json_t *root = json_pack("{s:s, s:[i, b, b, n, {}, []], s:{s:{s:s#}}, s:I}", "name",
                             "quote \" back \\ tab \t nl \n ctl \x01 \x1f slash / mu \xc2\xb5",
                             "list", 1, 1, 0, "nested", "deep", "bytes", "a\0b", (size_t)3,
                             "big", (json_int_t)-1234567890123LL);
    ck_assert_ptr_nonnull(root);
    for (int indent = 1; indent <= 2; indent++) {
        char *ours = cli_json_dumps(root, indent);
        char *theirs = json_dumps(root, JSON_INDENT(indent));
        ck_assert_str_eq(ours, theirs);
        json_t *back = json_loads(ours, JSON_ALLOW_NUL, NULL);
        ck_assert(json_equal(back, root));
        json_decref(back);
        free(ours);
        free(theirs);
    }
    json_decref(root);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("json_dump");
    TCase *tc = tcase_create("dump");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, reals_round_trip);
    tcase_add_test(tc, layout_and_strings);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return test_run(suite());
}
