/* test_reproduce_json.c -- results.json of somac reproduce is written
 * straight from the reproduction (cli/reproduce_json.c, issue 15): its bytes
 * must be those of the jansson tree the command built before, put together
 * here as it was (sweep_json(), efficiency_json(), cli_jpack() ...) and
 * written by cli_write_json() into an output directory (with provenance)
 * and, for --json, dumped with indent 2; for the paper's design and for
 * others (other N, a field sweep past the design, failures in the table).
 * The text reads back through jansson as the same tree.  A non-finite
 * number fails it with the message the tree gave. */
#include <string.h>
#include <unistd.h>

#include "testutil.h"
#include "cli.h"

static char dir[] = "/tmp/somac_test_rjson_XXXXXX";

/* ---- the tree, built as cli/cmd/reproduce.c built it ---- */

static json_t *adv_json(const somac_advance *a)
{
    json_t *theta = json_array(), *alpha = json_array(), *pivot = json_array();
    for (int t = 2; t <= a->segments; t++) {
        json_array_append_new(theta, cli_jreal(a->state[t - 2].theta));
        json_array_append_new(alpha, cli_jarray(a->state[t - 2].alpha, t));
        json_array_append_new(pivot, cli_jpoint(a->pivot[t - 2]));
    }
    return cli_jpack("{s:f, s:o, s:o, s:o, s:f, s:f}", "gamma", a->gamma, "theta", theta,
                     "alpha", alpha, "pivot", pivot, "sigma", a->sigma, "dmax", a->dmax);
}

static json_t *results_json(const somac_reproduction *r, int N)
{
    json_t *adv = json_array(), *shapes = json_array();
    int oka[64], okb[64];
    for (int g = 0; g < r->ngamma; g++) {
        json_array_append_new(adv, adv_json(&r->advance[g]));
        oka[g] = 1;
        okb[g] = r->nonopt_status[g] == SOMAC_OK;
    }
    for (int k = 0; k < r->nshape_t * r->nshape_theta; k++) {
        const somac_state *st = &r->shapes[k];
        json_t *o = cli_jpack("{s:i, s:f, s:s}", "free", 2 + k / r->nshape_theta, "theta",
                              r->shape_theta[k % r->nshape_theta], "status",
                              somac_strerror(r->shape_status[k]));
        if (r->shape_status[k] == SOMAC_OK) {
            json_t *m = json_array();
            for (int i = 0; i <= st->t; i++)
                json_array_append_new(m, cli_jpoint(st->pos[i]));
            json_object_set_new(o, "alpha", cli_jarray(st->alpha, st->t));
            json_object_set_new(o, "magnets", m);
        }
        json_array_append_new(shapes, o);
    }
    json_t *root = cli_jpack("{s:s, s:o, s:o, s:o, s:f, s:f, s:o}", "status", "ok", "kb",
                             cli_jarray(r->design.kb, N), "target",
                             cli_jpoint(r->design.target), "advance", adv, "sigma_max",
                             r->sigma_max, "dmax_max", r->dmax_max, "shapes", shapes);
    json_object_set_new(root, "field_sweep", sweep_json(r->field_sweep));
    json_object_set_new(root, "distance_sweep", sweep_json(r->distance_sweep));
    json_object_set_new(root, "kb_nonoptimized", cli_jarray(r->kb_nonopt, N));
    json_object_set_new(root, "efficiency", efficiency_json(r->ngamma, r->eff, oka));
    json_object_set_new(root, "efficiency_nonoptimized",
                        efficiency_json(r->ngamma, r->eff_nonopt, okb));
    return root;
}

/* ---- helpers ---- */

static char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    ck_assert_ptr_nonnull(f);
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *p = malloc((size_t)len + 1);
    ck_assert_ptr_nonnull(p);
    ck_assert_int_eq((long)fread(p, 1, (size_t)len, f), len);
    p[len] = '\0';
    fclose(f);
    *n = (size_t)len;
    return p;
}

/* the design of `somac reproduce --set ...` (which is provenance's design) */
static void load(cli_common *c, const char **sets, int nsets)
{
    char *argv[16] = {"reproduce"};
    int argc = 1;
    for (int i = 0; i < nsets; i++) {
        argv[argc++] = "--set";
        argv[argc++] = (char *)sets[i];
    }
    ck_assert_int_eq(cli_parse(argc, argv, "reproduce", "", NULL, 0, c), CLI_CONTINUE);
}

static int count_bad(const somac_reproduction *r)
{
    int bad = 0;
    for (int g = 0; g < r->ngamma; g++)
        bad += r->nonopt_status[g] != SOMAC_OK;
    for (int k = 0; k < r->nshape_t * r->nshape_theta; k++)
        bad += r->shape_status[k] != SOMAC_OK;
    const somac_sweep *sw[2] = {r->field_sweep, r->distance_sweep};
    for (int k = 0; k < 2; k++)
        for (int i = 0; i < sw[k]->ncases; i++)
            bad += sw[k]->cases[i].status != SOMAC_OK;
    return bad;
}

/* the streamed text against the tree for the design of sets; the number of
 * failed parts (non-optimised advancements, shapes, sweep cases) */
static int compare(const char **sets, int nsets, const char *name)
{
    cli_common c;
    load(&c, sets, nsets);
    somac *s = somac_create(&c.design);
    ck_assert_ptr_nonnull(s);
    somac_reproduction *r;
    ck_assert_int_eq(somac_reproduce(s, 2, NULL, NULL, &r), SOMAC_OK);
    int N = c.design.segments;

    /* the old way: the tree, written by cli_write_json() into DIR/NAME */
    char out[600], file[700];
    snprintf(out, sizeof out, "%s/%s", dir, name);
    json_t *root = results_json(r, N);
    ck_assert_ptr_nonnull(root);
    outdir o;
    ck_assert_int_eq(outdir_begin(&o, out), EXIT_OK);
    cli_write_json(&o, "results.json", json_incref(root)); /* adds provenance to root */
    ck_assert_int_eq(outdir_commit(&o), EXIT_OK);
    snprintf(file, sizeof file, "%s/results.json", out);
    size_t n_old;
    char *old = slurp(file, &n_old);

    char err[160] = "x";
    size_t n;
    char *text = reproduce_json(r, N, 1, &n, err, sizeof err);
    ck_assert_ptr_nonnull(text);
    ck_assert_str_eq(err, "");
    ck_assert_uint_eq(n, strlen(text));
    ck_assert_uint_eq(n + 1, n_old); /* the file ends with a newline */
    ck_assert_msg(memcmp(text, old, n) == 0 && old[n] == '\n', "%s: results.json differs", name);

    /* --json: the same tree with indent 2 */
    char *dump2 = cli_json_dumps(root, 2);
    char *text2 = reproduce_json(r, N, 2, &n, err, sizeof err);
    ck_assert_ptr_nonnull(text2);
    ck_assert_str_eq(text2, dump2);

    /* it parses, as the tree (reals bit for bit: json_equal compares them exactly) */
    json_error_t e;
    json_t *back = json_loads(text, 0, &e);
    ck_assert_msg(back != NULL, "%s at line %d", e.text, e.line);
    ck_assert(json_equal(back, root));
    ck_assert(json_is_object(json_object_get(json_object_get(back, "provenance"), "design")));

    int bad = count_bad(r);
    json_decref(back);
    json_decref(root);
    free(dump2);
    free(text2);
    free(text);
    free(old);
    somac_reproduction_free(r);
    somac_free(s);
    return bad;
}

START_TEST(paper_design)
{
    compare(NULL, 0, "paper");
}
END_TEST

START_TEST(other_designs)
{
    /* fewer springs, another angle and field, explicit stiffness in provenance */
    const char *a[] = {"spring.segments=4", "spring.design_angle=60deg", "field.strength=30mT"};
    compare(a, 3, "four");
    /* a design whose comparison, shapes or sweep cases partly fail: the
     * statuses and reasons in the text */
    const char *b[] = {"spring.segments=9", "field.strength=15mT"};
    int bad = compare(b, 2, "nine");
    ck_assert_msg(bad > 0, "the second design was meant to exercise failed parts");
}
END_TEST

START_TEST(non_finite)
{
    cli_common c;
    load(&c, NULL, 0);
    somac *s = somac_create(&c.design);
    somac_reproduction *r;
    ck_assert_int_eq(somac_reproduce(s, 1, NULL, NULL, &r), SOMAC_OK);
    char err[160];
    size_t n = 7;
    double keep = r->sigma_max;
    r->sigma_max = INFINITY; /* a member: named by its key */
    ck_assert_ptr_null(reproduce_json(r, c.design.segments, 1, &n, err, sizeof err));
    ck_assert_str_eq(err, "sigma_max = inf is not a finite number");
    r->sigma_max = keep;
    r->design.kb[1] = NAN; /* an array element */
    ck_assert_ptr_null(reproduce_json(r, c.design.segments, 1, &n, err, sizeof err));
    ck_assert_str_eq(err, "a value nan is not a finite number");
    somac_reproduction_free(r);
    somac_free(s);
}
END_TEST

/* provenance.json beside CSV files (the commit hook), streamed: the text of
 * the tree {"csv": [...]} that cli_write_json() wrote (with provenance) */
START_TEST(csv_provenance)
{
    cli_common c;
    const char *sets[] = {"spring.stiffness=1e-5,2e-5,3e-5,4e-5,5e-5,6e-5"};
    load(&c, sets, 1);
    const char *names[] = {"a.csv", "notes.md", "b \"q\".csv"};
    char out[2][600], file[640];
    size_t n[2];
    char *text[2];
    for (int k = 0; k < 2; k++) {
        snprintf(out[k], sizeof out[k], "%.500s/prov%d", dir, k);
        outdir o;
        ck_assert_int_eq(outdir_begin(&o, out[k]), EXIT_OK);
        json_t *csv = json_array();
        for (int i = 0; i < 3; i++) {
            ck_assert_int_eq(outdir_write(&o, names[i], "x\n", 2), 0);
            if (i != 1)
                json_array_append_new(csv, json_string(names[i]));
        }
        if (k == 0) /* the old way */
            cli_write_json(&o, "provenance.json", cli_jpack("{s:o}", "csv", csv));
        else {
            json_decref(csv);
            ck_assert_int_eq(cli_csv_provenance(&o), 0);
        }
        ck_assert_int_eq(outdir_commit(&o), EXIT_OK);
        snprintf(file, sizeof file, "%.600s/provenance.json", out[k]);
        text[k] = slurp(file, &n[k]);
    }
    ck_assert_uint_eq(n[0], n[1]);
    ck_assert_str_eq(text[0], text[1]);
    ck_assert_ptr_nonnull(strstr(text[1], "spring.stiffness"));
    free(text[0]);
    free(text[1]);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("reproduce_json");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, paper_design);
    tcase_add_test(tc, other_designs);
    tcase_add_test(tc, non_finite);
    tcase_add_test(tc, csv_provenance);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return test_run_in_tmpdir(suite(), dir);
}
