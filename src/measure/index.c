/* index.c -- captures (or groups of them) by key in O(1): open addressing
 * over (experiment, angle, t, trial). */
#include <stdlib.h>
#include <string.h>

#include "measure_impl.h"

int somac__index_init(somac__index *ix, int n)
{
    size_t cap = 16;
    while (cap < 2 * (size_t)(n > 0 ? n : 1))
        cap *= 2;
    ix->mask = cap - 1;
    ix->key = malloc(cap * sizeof *ix->key);
    ix->val = malloc(cap * sizeof *ix->val);
    if (!ix->key || !ix->val) {
        somac__index_free(ix);
        return SOMAC_ENOMEM;
    }
    for (size_t i = 0; i < cap; i++)
        ix->val[i] = -1;
    return SOMAC_OK;
}

void somac__index_free(somac__index *ix)
{
    free(ix->key);
    free(ix->val);
    ix->key = NULL;
    ix->val = NULL;
}

static size_t key_hash(const somac__ckey *k)
{
    double a = k->angle + 0.0; /* -0 and +0 alike */
    unsigned long long bits;
    memcpy(&bits, &a, sizeof bits);
    unsigned long long h = bits * 0x9e3779b97f4a7c15ull;
    h ^= ((unsigned long long)(unsigned)k->experiment << 40) ^ ((unsigned long long)(unsigned)k->t << 20)
         ^ (unsigned long long)(unsigned)k->trial;
    h *= 0xff51afd7ed558ccdull;
    return (size_t)(h ^ (h >> 29));
}

int somac__index_get(somac__index *ix, const somac__ckey *k, int insert)
{
    for (size_t i = key_hash(k) & ix->mask;; i = (i + 1) & ix->mask) {
        if (ix->val[i] < 0) {
            if (insert < 0)
                return -1;
            ix->key[i] = *k;
            return ix->val[i] = insert;
        }
        const somac__ckey *q = &ix->key[i];
        if (q->experiment == k->experiment && q->angle == k->angle && q->t == k->t
            && q->trial == k->trial)
            return ix->val[i];
    }
}
