/* numfmt.c -- the shortest decimal that reads back as the same double.
 *
 * The output is the first of %.15g, %.16g, %.17g that strtod() turns back
 * into v bit for bit (%g drops trailing zeros, so 0.1 prints as "0.1";
 * every decimal of at most 15 digits prints as written, since no other
 * 15-digit decimal lies within half an ulp of it).
 *
 * Fast path, for 1e-6 <= |v| < 2^53 (every number a sweep, a table or a
 * shape writes but solver noise): exact integer arithmetic in 128 bits, no
 * snprintf() or strtod().  v = m 2^-s (m the 53-bit significand, 0 <= s <=
 * 72), and with E = floor(log10 |v|), k = 16 - E in 1..22, M = m 10^k is
 * exact (< 2^127) and v 10^k = M / 2^s.  The p-digit candidate (p = 15, 16,
 * 17) is D = M / (10^(17-p) 2^s) rounded half to even, which is what
 * glibc's %.{p}e gives; it reads back as v iff C = D 10^(17-p) lies within
 * half an ulp of v 10^k, i.e. |C 2^(s+1) - 2M| <= 10^k (the lower half gap
 * is half as wide when m = 2^52; a tie reads back as the even significand).
 * Everything else (zero, subnormals, extremes, non-finite) takes the
 * snprintf()/strtod() search, the reference the tests compare against.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util_impl.h"
#include "somac/io.h"

typedef unsigned __int128 u128;

/* v by search over %.15g, %.16g, %.17g with strtod(); into tmp (>= 32 bytes). */
static int fmt_search(char *tmp, double v)
{
    int len = 0;
    if (!isfinite(v))
        return snprintf(tmp, SOMAC__FMT_DOUBLE_MAX, "%g", v);
    for (int prec = 15; prec <= 17; prec++) {
        len = snprintf(tmp, SOMAC__FMT_DOUBLE_MAX, "%.*g", prec, v);
        double back = strtod(tmp, NULL);
        if (memcmp(&back, &v, sizeof v) == 0)
            break;
    }
    return len;
}

static const uint64_t p10[23] = {1ull,
                                 10ull,
                                 100ull,
                                 1000ull,
                                 10000ull,
                                 100000ull,
                                 1000000ull,
                                 10000000ull,
                                 100000000ull,
                                 1000000000ull,
                                 10000000000ull,
                                 100000000000ull,
                                 1000000000000ull,
                                 10000000000000ull,
                                 100000000000000ull,
                                 1000000000000000ull,
                                 10000000000000000ull,
                                 100000000000000000ull,
                                 1000000000000000000ull,
                                 10000000000000000000ull,
                                 0,
                                 0,
                                 0};

/* 10^k, k <= 22, exactly */
static u128 pow10_128(int k)
{
    return k <= 19 ? (u128)p10[k] : (u128)p10[19] * p10[k - 19];
}

/* M / (10^j 2^s) rounded half to even (j <= 2, s <= 71, M / 2^s < 2^63):
 * q0 = M >> s and the fraction r0 / 2^s, then q0 = 10^j q + rem in 64 bits;
 * the remainder of the whole is (rem + r0 / 2^s) / 10^j, compared with 1/2
 * as 2 r0 against (10^j - 2 rem) 2^s. */
static uint64_t round_div(u128 M, int j, int s)
{
    uint64_t q0 = (uint64_t)(M >> s);
    u128 r0 = s ? M & (((u128)1 << s) - 1) : 0;
    uint64_t q = j == 0 ? q0 : j == 1 ? q0 / 10 : q0 / 100;
    int64_t D = (int64_t)p10[j] - 2 * (int64_t)(q0 - q * p10[j]);
    int cmp; /* the remainder against one half: -1, 0, 1 */
    if (D < 0)
        cmp = 1;
    else {
        u128 X = 2 * r0, H = (u128)(uint64_t)D << s;
        cmp = X > H ? 1 : X == H ? 0 : -1;
    }
    if (cmp > 0 || (cmp == 0 && (q & 1)))
        q++;
    return q;
}

/* the fast path: the length written into tmp, or 0 when v is outside it */
static int fmt_fast(char *tmp, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    int be = (int)((bits >> 52) & 0x7ff);
    if (be < 1023 - 19 || be > 1023 + 52)
        return 0;
    uint64_t m = (bits & 0xFFFFFFFFFFFFFull) | (1ull << 52);
    int s = 1075 - be; /* |v| = m 2^-s, 0 <= s <= 71 */
    /* floor(log10 |v|) or one less: floor(e2 log10 2) (78913 / 2^18 =
     * 0.30103...), corrected below */
    int e2 = be - 1023;
    int E = (e2 * 78913) >> 18;
    u128 M;
    uint64_t d17;
    for (int tries = 0;; tries++) {
        int k = 16 - E;
        if (k < 1 || k > 22 || tries > 3)
            return 0;
        M = (u128)m * pow10_128(k);
        d17 = round_div(M, 0, s);
        if (d17 >= p10[17])
            E++;
        else if (d17 < p10[16])
            E--;
        else
            break;
    }
    int k = 16 - E;
    u128 tenk = pow10_128(k);
    uint64_t D = d17;
    int p = 17;
    for (int prec = 15; prec <= 16; prec++) {
        int j = 17 - prec;
        uint64_t d = round_div(M, j, s);
        u128 X = (u128)(d * p10[j]) << (s + 1), twoM = 2 * M;
        int ok;
        if (X >= twoM)
            ok = X - twoM < tenk || (X - twoM == tenk && !(m & 1));
        else if (m == (1ull << 52) && be > 1)
            ok = 2 * twoM - 2 * X <= tenk; /* half the gap below; a tie reads as m */
        else
            ok = twoM - X < tenk || (twoM - X == tenk && !(m & 1));
        if (ok) {
            D = d;
            p = prec;
            break;
        }
    }
    int e10 = E;
    if (D >= p10[p]) { /* rounded up to the next power of ten */
        D /= 10;
        e10++;
    }
    /* the p digits of D, without trailing zeros */
    char dig[20];
    int nd = p;
    for (int i = p - 1; i >= 0; i--) {
        dig[i] = (char)('0' + D % 10);
        D /= 10;
    }
    while (nd > 1 && dig[nd - 1] == '0')
        nd--;
    char *o = tmp;
    if (v < 0)
        *o++ = '-';
    if (e10 < -4 || e10 >= p) { /* %g's exponent form */
        *o++ = dig[0];
        if (nd > 1) {
            *o++ = '.';
            memcpy(o, dig + 1, (size_t)nd - 1);
            o += nd - 1;
        }
        *o++ = 'e';
        *o++ = e10 < 0 ? '-' : '+';
        int ae = e10 < 0 ? -e10 : e10;
        if (ae >= 100)
            *o++ = (char)('0' + ae / 100);
        *o++ = (char)('0' + ae / 10 % 10);
        *o++ = (char)('0' + ae % 10);
    } else if (e10 < 0) { /* 0.000ddd */
        *o++ = '0';
        *o++ = '.';
        for (int i = 0; i < -e10 - 1; i++)
            *o++ = '0';
        memcpy(o, dig, (size_t)nd);
        o += nd;
    } else { /* ddd.ddd or ddd000 */
        int ip = e10 + 1;
        for (int i = 0; i < ip; i++)
            *o++ = i < nd ? dig[i] : '0';
        if (nd > ip) {
            *o++ = '.';
            memcpy(o, dig + ip, (size_t)(nd - ip));
            o += nd - ip;
        }
    }
    *o = '\0';
    return (int)(o - tmp);
}

int somac__fmt_double(char *buf, size_t size, double v)
{
    char tmp[SOMAC__FMT_DOUBLE_MAX];
    int len = fmt_fast(tmp, v);
    if (len == 0)
        len = fmt_search(tmp, v);
    if ((size_t)len < size)
        memcpy(buf, tmp, (size_t)len + 1);
    else if (size > 0)
        buf[0] = '\0';
    return len;
}

int somac__fmt_double_reference(char *buf, size_t size, double v)
{
    char tmp[SOMAC__FMT_DOUBLE_MAX];
    int len = fmt_search(tmp, v);
    if ((size_t)len < size)
        memcpy(buf, tmp, (size_t)len + 1);
    else if (size > 0)
        buf[0] = '\0';
    return len;
}

int somac_format_double(char *buf, size_t size, double v)
{
    return somac__fmt_double(buf, size, v);
}
