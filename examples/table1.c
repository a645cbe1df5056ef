/* examples/table1.c -- the paper's Table I and the gamma = 130 deg pivot
 * errors through the C API.  Built and run by the test suite. */
#include <stdio.h>

#include <somac.h>

int main(void)
{
    somac_design d;
    somac_design_default(&d); /* the paper's SO-MAC; change fields here */
    somac *s = somac_create(&d);
    if (!s || somac_status_of(s) != SOMAC_OK) {
        fprintf(stderr, "bad design: %s\n", s ? somac_errmsg(s) : "out of memory");
        return 1;
    }
    static somac_stiffness_design sd; /* results are plain structs */
    if (somac_stiffness_design_of(s, &sd) != SOMAC_OK) {
        fprintf(stderr, "design: %s\n", somac_errmsg(s));
        return 1;
    }
    for (int n = 0; n < sd.segments; n++)
        printf("k_b,%d = %.2f e-5 N m/rad (Table I: %.2f)\n", n + 1, sd.kb[n] * 1e5,
               somac_paper.table1_kb[n]);

    static somac_advance a;
    if (somac_advance_gamma(s, 130.0 * 3.14159265358979323846 / 180.0, &a) != SOMAC_OK) {
        fprintf(stderr, "advance: %s\n", somac_errmsg(s));
        return 1;
    }
    printf("gamma = 130 deg: sigma = %.4f mm, d_max = %.4f mm\n", a.sigma * 1e3,
           a.dmax * 1e3);
    somac_free(s);
    return 0;
}
