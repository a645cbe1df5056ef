/* catalogue.c -- a catalogue of stock springs (CSV), each with its k_b from
 * the measured k_c if given, else from Wahl's formulas. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "spring_impl.h"

int somac_catalogue_read(const char *path, somac_catalogue_item **items, int *nitems,
                       char *msg, size_t n)
{
    *items = NULL;
    *nitems = 0;
    somac_csv *c;
    int rc = somac_csv_read(path, &c, msg, n);
    if (rc)
        return rc;
    static const char *need[] = {"id", "wire", "outer", "coils"};
    int col[4];
    for (int k = 0; k < 4; k++)
        if ((col[k] = somac_csv_find(c, need[k])) < 0) {
            somac__msg(msg, n, "%s: missing column '%s' (need id, wire [mm], outer [mm], "
                       "coils; optional stock, kc [N/m])", path, need[k]);
            somac_csv_free(c);
            return SOMAC_EINVAL;
        }
    int cstock = somac_csv_find(c, "stock"), ckc = somac_csv_find(c, "kc");
    int rows = somac_csv_rows(c);
    /* the items, then their ids, in one block: free(items) frees both */
    size_t idbytes = 0;
    for (int i = 0; i < rows; i++)
        idbytes += strlen(somac_csv_cell(c, i, col[0])) + 1;
    size_t nit = rows > 0 ? (size_t)rows : 1;
    /* within the file's size, which somac_csv_read() bounds */
    somac_catalogue_item *it = idbytes <= SOMAC_CSV_MAX_BYTES && nit <= SOMAC_CSV_MAX_BYTES
                             ? calloc(1, nit * sizeof *it + idbytes) : NULL;
    if (!it) {
        somac_csv_free(c);
        somac__msg(msg, n, "%s: out of memory", path);
        return SOMAC_ENOMEM;
    }
    char *idp = (char *)(it + nit);
    for (int i = 0; i < rows; i++) {
        somac_catalogue_item *x = &it[i];
        somac_spring_default(&x->spring);
        x->line = somac_csv_line(c, i);
        const char *id = somac_csv_cell(c, i, col[0]);
        char t[SOMAC_SANITIZE_MAX];
        rc = SOMAC_EINVAL;
        if (!*id) {
            somac__msg(msg, n, "%s:%d: column 'id': empty id", path, x->line);
            goto fail;
        }
        for (const char *p = id; *p; p++)
            if ((unsigned char)*p < 0x20 || *p == 0x7f) {
                somac__msg(msg, n, "%s:%d: column 'id': '%s' holds a control character", path,
                           x->line, somac_sanitize(id, t, sizeof t));
                goto fail;
            }
        size_t idlen = strlen(id) + 1;
        memcpy(idp, id, idlen);
        x->id = idp;
        idp += idlen;
        double v;
        if ((rc = somac_csv_number(c, i, col[1], SOMAC_Q_LENGTH, &x->spring.wire, msg, n))
            || (rc = somac_csv_number(c, i, col[2], SOMAC_Q_LENGTH, &x->spring.outer, msg, n))
            || (rc = somac_csv_number(c, i, col[3], SOMAC_Q_NUMBER, &x->spring.coils, msg, n)))
            goto fail;
        x->stock = 1;
        if (cstock >= 0) {
            if ((rc = somac_csv_number(c, i, cstock, SOMAC_Q_NUMBER, &v, msg, n)))
                goto fail;
            if (v < 0 || v != floor(v) || v > 1e6) {
                somac__msg(msg, n, "%s:%d: column 'stock': %g is not a count", path,
                           x->line, v);
                rc = SOMAC_EINVAL;
                goto fail;
            }
            x->stock = (int)v;
        }
        if (ckc >= 0 && *somac_csv_cell(c, i, ckc)) {
            if ((rc = somac_csv_number(c, i, ckc, SOMAC_Q_SPRING_RATE, &x->kc_measured, msg, n)))
                goto fail;
            if (!(x->kc_measured > 0)) {
                somac__msg(msg, n, "%s:%d: column 'kc': must be positive", path, x->line);
                rc = SOMAC_EINVAL;
                goto fail;
            }
        }
        somac_spring_props pr;
        char sub[256];
        if (somac_spring_eval(&x->spring, NULL, &pr, sub, sizeof sub)) {
            somac__msg(msg, n, "%s:%d: spring '%s': %s", path, x->line,
                       somac_sanitize(x->id, t, sizeof t), sub);
            rc = SOMAC_EINVAL;
            goto fail;
        }
        x->kc = x->kc_measured > 0 ? x->kc_measured : pr.kc;
        x->kb = x->kc_measured > 0 ? somac_spring_kb_from_kc(x->kc_measured, pr.D, x->spring.E,
                                                             x->spring.nu)
                                   : pr.kb;
        for (int j = 0; j < i; j++)
            if (!strcmp(it[j].id, x->id)) {
                somac__msg(msg, n, "%s:%d: spring id '%s' already on line %d", path, x->line,
                           somac_sanitize(x->id, t, sizeof t), it[j].line);
                rc = SOMAC_EINVAL;
                goto fail;
            }
    }
    somac_csv_free(c);
    *items = it;
    *nitems = rows;
    return SOMAC_OK;
fail:
    free(it);
    somac_csv_free(c);
    return rc;
}

void somac_catalogue_free(somac_catalogue_item *items)
{
    free(items); /* the ids live in the same block */
}
