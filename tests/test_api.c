/* test_api.c -- the one error convention and the free functions of the
 * public API (issue 12, item 9; the rule is written at the top of
 * include/somac/core.h):
 *   - every call that can fail returns a somac_status (0 or negative);
 *     SOMAC_FIELD_* of the field layer are the same numbers;
 *   - a call on a context records its status and message on the context;
 *   - every other call writes its message to (msg, msglen), which may be
 *     NULL / 0 and is never overrun;
 *   - every allocating call has a free function that accepts NULL. */
#include <check.h>
#include <math.h>
#include <string.h>

#include "somac.h"

_Static_assert((int)SOMAC_FIELD_EINVAL == (int)SOMAC_EINVAL, "one status enum");
_Static_assert((int)SOMAC_FIELD_ENOCONV == (int)SOMAC_ENOCONV, "one status enum");
_Static_assert((int)SOMAC_FIELD_ENOMEM == (int)SOMAC_ENOMEM, "one status enum");

/* Context-free calls: the same status with msg NULL, with a 1-byte buffer
 * (cut, still NUL-terminated) and with a full buffer (the whole line). */
START_TEST(message_buffer_may_be_null)
{
    somac_design d;
    somac_design_default(&d);
    double v;
    char small[1] = {'x'}, big[300];
    ck_assert_int_eq(somac_design_set(&d, "field.colour=red", NULL, 0), SOMAC_EINVAL);
    ck_assert_int_eq(somac_design_set(&d, "field.colour=red", small, sizeof small), SOMAC_EINVAL);
    ck_assert_int_eq(small[0], '\0');
    ck_assert_int_eq(somac_design_set(&d, "field.colour=red", big, sizeof big), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(big, "unknown key"));
    ck_assert_int_eq(somac_parse_quantity("abc", SOMAC_Q_LENGTH, &v, NULL, 0), SOMAC_EINVAL);
    ck_assert_int_eq(somac_design_load(&d, "/nonexistent/x.ini", NULL, 0), SOMAC_EINVAL);
    somac_csv *c = (somac_csv *)&d;
    ck_assert_int_eq(somac_csv_read("/nonexistent/x.csv", &c, NULL, 0), SOMAC_EINVAL);
    somac_catalogue_item *items = NULL;
    int n = 0;
    ck_assert_int_eq(somac_catalogue_read("/nonexistent/x.csv", &items, &n, NULL, 0),
                     SOMAC_EINVAL);
    ck_assert_ptr_null(items);
    somac_source *src = NULL;
    ck_assert_int_eq(somac_source_uniform(-1.0, &src, NULL, 0), SOMAC_EINVAL);
    ck_assert_ptr_null(src);
    somac_axis ax;
    ck_assert_int_eq(somac_axis_parse("field.strength", &ax, NULL, 0), SOMAC_EINVAL);
    double list[4];
    ck_assert_int_eq(somac_parse_list("1,2,3,4,5", SOMAC_Q_NUMBER, list, 4, &n, NULL, NULL, 0),
                     SOMAC_EINVAL);
    somac_push_opts po;
    somac_push_default(&po);
    po.mu_k = po.mu_s + 1.0;
    ck_assert_int_eq(somac_push_check(&po, NULL, 0), SOMAC_EINVAL);
    ck_assert_int_eq(somac_push_check(&po, small, sizeof small), SOMAC_EINVAL);
    ck_assert_int_eq(small[0], '\0');
    /* a bad grid: EINVAL, *out NULL (nothing to free) */
    somac_spring sp;
    somac_spring_default(&sp);
    somac_spring_grid g;
    somac_spring_grid_for(&d, &g);
    g.nwire = 0;
    somac_spring_candidate *cs = (somac_spring_candidate *)&d;
    ck_assert_int_eq(somac_spring_search(&sp, &d, &g, 1e-5, &cs, &n, NULL, 0), SOMAC_EINVAL);
    ck_assert_ptr_null(cs);
}
END_TEST

/* A call on a context: the status and the reason live on the context, and
 * the next successful call clears them. */
START_TEST(context_records_the_error)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    ck_assert_ptr_nonnull(s);
    ck_assert_int_eq(somac_status_of(s), SOMAC_OK);
    static somac_advance a;
    ck_assert_int_eq(somac_advance_gamma(s, 4.0, &a), SOMAC_EINVAL); /* gamma > pi */
    ck_assert_int_eq(somac_status_of(s), SOMAC_EINVAL);
    ck_assert_msg(strlen(somac_errmsg(s)) > 0 && !strchr(somac_errmsg(s), '\n'), "'%s'",
                  somac_errmsg(s));
    ck_assert_int_eq(somac_advance_gamma(s, M_PI / 2, &a), SOMAC_OK);
    ck_assert_int_eq(somac_status_of(s), SOMAC_OK);
    somac_free(s);
    /* a rejected design: a context, with the reason on it */
    d.segments = 1;
    s = somac_create(&d);
    ck_assert_ptr_nonnull(s);
    ck_assert_int_eq(somac_status_of(s), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(somac_errmsg(s), "spring.segments"));
    somac_free(s);
}
END_TEST

/* Every allocating call has its free, and each free accepts NULL. */
START_TEST(every_free_accepts_null)
{
    somac_free(NULL);
    somac_source_free(NULL);
    somac_csv_free(NULL);
    somac_measurements_free(NULL);
    somac_validation_free(NULL);
    somac_phantom_free(NULL);
    somac_nav_result_free(NULL);
    somac_optimize_free(NULL);
    somac_push_free(NULL);
    somac_reproduction_free(NULL);
    somac_spring_candidates_free(NULL);
    somac_catalogue_free(NULL);
    somac_sweep_free(NULL);
    somac_tol_free(NULL);
    /* and the allocation of a search is released by its own free (LSan) */
    somac_design d;
    somac_design_default(&d);
    somac_spring sp;
    somac_spring_default(&sp);
    somac_spring_grid g;
    somac_spring_grid_for(&d, &g);
    somac_spring_candidate *cs;
    int n;
    ck_assert_int_eq(somac_spring_search(&sp, &d, &g, 0, &cs, &n, NULL, 0), SOMAC_OK);
    ck_assert_int_gt(n, 0);
    somac_spring_candidates_free(cs);
}
END_TEST

/* Queries that cannot fail say "not found" with -1, not a status. */
START_TEST(queries)
{
    ck_assert_int_eq(somac_key_index("field.colour"), -1);
    ck_assert_int_ge(somac_key_index("field.strength"), 0);
    somac_key_info k;
    ck_assert_int_eq(somac_key_info_of(-1, &k), SOMAC_EINVAL);
    ck_assert_str_eq(somac_strerror(SOMAC_EINVAL), "invalid argument");
}
END_TEST

int main(void)
{
    Suite *s = suite_create("api");
    TCase *tc = tcase_create("api");
    tcase_add_test(tc, message_buffer_may_be_null);
    tcase_add_test(tc, context_records_the_error);
    tcase_add_test(tc, every_free_accepts_null);
    tcase_add_test(tc, queries);
    suite_add_tcase(s, tc);
    SRunner *r = srunner_create(s);
    srunner_run_all(r, CK_NORMAL);
    int failed = srunner_ntests_failed(r);
    srunner_free(r);
    return failed ? 1 : 0;
}
