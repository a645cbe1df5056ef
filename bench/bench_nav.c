/* bench_nav.c -- the simulated bronchoscopic navigation of the three shipped
 * paths (default options: 400 px camera, the controller's image at 100 px,
 * 1 mm pushes, no frames written): per path the time, the states, the time
 * per state and per push; then the whole procedure (three paths), and one
 * 400 px render and one 100 px render; medians over R samples (not a test).
 *
 * Usage: somac_bench_nav [PHANTOM.json] [--repeat R]   (default
 * data/phantom_bronchial.json, R = 3) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "somac.h"
#include "bench_util.h"

int main(int argc, char **argv)
{
    const char *file = "data/phantom_bronchial.json";
    int R = 3;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--repeat") && i + 1 < argc)
            R = atoi(argv[++i]);
        else
            file = argv[i];
    }
    if (R < 1 || R > 100) {
        fprintf(stderr, "somac_bench_nav: --repeat R with R in 1..100\n");
        return 2;
    }
    char msg[256];
    somac_phantom *ph = NULL;
    if (somac_phantom_read(file, &ph, msg, sizeof msg)) {
        fprintf(stderr, "somac_bench_nav: %s\n", msg);
        return 1;
    }
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    somac_nav_opts o;
    somac_nav_default(&o);
    double t[100], tot[100] = {0};
    printf("Simulated navigation, shipped phantom, default options (medians of %d)\n", R);
    printf("  path   reached   states   pushes   time [s]   per state [ms]   per push [ms]\n");
    for (int k = 0; k < somac_phantom_n_paths(ph); k++) {
        somac_nav_result r = {0};
        for (int i = 0; i < R; i++) {
            somac_nav_result_free(&r);
            double t0 = now();
            if (somac_navigate(s, ph, k, &o, NULL, NULL, NULL, NULL, &r)) {
                fprintf(stderr, "somac_bench_nav: %s\n", somac_errmsg(s));
                return 1;
            }
            t[i] = now() - t0;
            tot[i] += t[i];
        }
        double m = median(t, R);
        printf("  %-6s %-9s %6d   %6d   %8.3f   %14.3f   %13.3f\n", somac_phantom_path_name(ph, k),
               r.reached ? "yes" : "no", r.n, r.pushes, m, 1e3 * m / r.n,
               1e3 * m / (r.pushes > 0 ? r.pushes : 1));
        somac_nav_result_free(&r);
    }
    printf("  the whole procedure (all paths): %.3f s\n", median(tot, R));
    /* one render at 400 and at 100 px from the trachea's top */
    static unsigned char img[400 * 400];
    double eye[3] = {0, -0.01, 0}, dir[3] = {0, -1, 0}, up[3] = {0, 0, 1};
    for (int w = 400; w >= 100; w -= 300) {
        somac_camera c;
        somac_camera_default(&c);
        c.width = c.height = w;
        for (int i = 0; i < R; i++) {
            double t0 = now();
            somac_camera_render(ph, &c, eye, dir, up, img);
            t[i] = now() - t0;
        }
        printf("  one %d px render in the trachea: %.2f ms\n", w, 1e3 * median(t, R));
    }
    somac_free(s);
    somac_phantom_free(ph);
    return 0;
}
