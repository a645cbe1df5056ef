/* fuzz_catalog.c -- the spring catalogue (somac_catalogue_read), then the
 * selection for the paper's design (somac_select_springs), as `somac select
 * --catalogue` does.  Contract: a catalogue read has unique ids and positive
 * springs; a selection uses every unit at most its stock. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "somac.h"
#include "fuzz.h"

static somac_design design;
static double kb[SOMAC_MAX_SEGMENTS];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    somac_design_default(&design);
    somac *s = somac_create(&design);
    FUZZ_CHECK(s && somac_kb(s, kb) == SOMAC_OK);
    somac_free(s);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size);
    somac_catalogue_item *items = (somac_catalogue_item *)&items; /* must be reset */
    int n = -1;
    char msg[FUZZ_MSG];
    fuzz_msg_reset(msg, sizeof msg);
    int rc = somac_catalogue_read(path, &items, &n, msg, sizeof msg);
    FUZZ_CHECK(rc == SOMAC_OK || rc == SOMAC_EINVAL);
    if (rc) {
        fuzz_msg_check(msg, sizeof msg);
        FUZZ_CHECK(items == NULL && n == 0);
        return 0;
    }
    FUZZ_CHECK(n >= 0 && items != NULL);
    for (int i = 0; i < n; i++) {
        const somac_catalogue_item *x = &items[i];
        FUZZ_CHECK(x->id != NULL);
        FUZZ_CHECK(x->stock >= 0 && x->line >= 2);
        FUZZ_CHECK(x->spring.wire > 0 && x->spring.outer > x->spring.wire);
        FUZZ_CHECK(!isnan(x->kb) && !isnan(x->kc));
        if (fuzz_strict("ids"))
            FUZZ_CHECK(*x->id);
        if (fuzz_strict("finite"))
            FUZZ_CHECK(isfinite(x->kb) && x->kb > 0 && isfinite(x->kc) && x->kc > 0);
        for (int j = 0; j < i; j++)
            FUZZ_CHECK(strcmp(items[j].id, x->id) != 0);
    }
    int N = design.segments, choice[SOMAC_MAX_SEGMENTS];
    fuzz_msg_reset(msg, sizeof msg);
    rc = somac_select_springs(&design, kb, N, items, n, choice, msg, sizeof msg);
    FUZZ_CHECK(rc == SOMAC_OK || rc == SOMAC_EDESIGN || rc == SOMAC_EINVAL);
    if (rc) {
        fuzz_msg_check(msg, sizeof msg);
    } else {
        int *used = calloc((size_t)n + 1, sizeof *used);
        FUZZ_CHECK(used != NULL);
        for (int k = 0; k < N; k++) {
            FUZZ_CHECK(choice[k] >= 0 && choice[k] < n);
            FUZZ_CHECK(++used[choice[k]] <= items[choice[k]].stock);
        }
        free(used);
    }
    free(items);
    return 0;
}
