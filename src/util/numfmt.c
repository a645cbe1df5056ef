/* numfmt.c -- the shortest decimal that reads back as the same double.
 *
 * The output is the first of %.15g, %.16g, %.17g that strtod() turns back
 * into v bit for bit (%g drops trailing zeros, so 0.1 prints as "0.1";
 * every decimal of at most 15 digits prints as written, since no other
 * 15-digit decimal lies within half an ulp of it).
 *
 * Fast path, for +-0 ("0", "-0") and 1e-6 <= |v| < 2^53 (every number a
 * sweep, a table or a shape writes but solver noise): exact integer
 * arithmetic in 128 bits, no snprintf() or strtod().  v = m 2^-s (m the
 * 53-bit significand, 0 <= s <= 72), and with E = floor(log10 |v|), k = 16 -
 * E in 1..22, M = m 10^k is exact (< 2^127) and v 10^k = M / 2^s = q0 +
 * r0 / 2^s.  The p-digit candidate (p = 15, 16, 17) is D = M / (10^(17-p)
 * 2^s) rounded half to even, which is what glibc's %.{p}e gives (all three
 * from q0 and r0); it reads back as v iff C = D 10^(17-p) lies within half
 * an ulp of v 10^k, i.e. |C 2^(s+1) - 2M| <= 10^k (the lower half gap is
 * half as wide when m = 2^52; a tie reads back as the even significand).
 * somac_format_g() takes the same path for %.{prec}g: D = M / (10^(17-prec)
 * 2^s) rounded half to even from q0 and r0 (glibc's rounding of the exact
 * value), then the same %g layout with p = prec.
 * The digits are written two at a time.  Everything else (subnormals,
 * extremes, non-finite) takes the snprintf()/strtod() search, the reference
 * the tests compare against string for string (tests/test_solve_fmt.c).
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

/* v 10^k = M / 2^s = q0 + r0 / 2^s (q0 < 2^63, 0 <= r0 < 2^s, s <= 71).
 * The candidates are rounded from q0 and r0, half to even: for 10^j = 1 the
 * fraction r0 / 2^s against 1/2; for 10^j = 10, 100 (even) q0 = 10^j q + rem
 * and (rem + r0 / 2^s) against 10^j / 2: below when 2 rem < 10^j (then
 * 2 rem <= 10^j - 2), above when 2 rem > 10^j, a tie only when also r0 = 0. */
static uint64_t round_0(uint64_t q0, u128 r0, int s)
{
    if (s == 0)
        return q0; /* an integer */
    u128 half = (u128)1 << (s - 1);
    return q0 + (r0 > half || (r0 == half && (q0 & 1)));
}

static inline uint64_t round_j(uint64_t q0, int exact, uint64_t pj)
{
    uint64_t q = q0 / pj, rem2 = 2 * (q0 - q * pj);
    return q + (rem2 > pj || (rem2 == pj && (!exact || (q & 1))));
}

/* C (a candidate times 10^j) reads back as v: within half an ulp of
 * v 10^k = M / 2^s, i.e. |C 2^s - M| against 10^k / 2 (the gap below is half
 * as wide when m = 2^52; a tie reads back as the even significand m);
 * C 2^s - M = (C - q0) 2^s - r0. */
static int reads_back(uint64_t C, uint64_t q0, u128 r0, int s, u128 tenk, uint64_t m, int be)
{
    u128 d2; /* twice the distance from C to v 10^k, in units of 2^-s */
    if (C > q0) {
        d2 = 2 * (((u128)(C - q0) << s) - r0);
        return d2 < tenk || (d2 == tenk && !(m & 1));
    }
    d2 = 2 * (((u128)(q0 - C) << s) + r0);
    if (m == (1ull << 52) && be > 1)
        return 2 * d2 <= tenk; /* half the gap below; a tie reads as m */
    return d2 < tenk || (d2 == tenk && !(m & 1));
}

/* "00" "01" .. "99": two digits at a time */
static const char d100[201] = "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
                              "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
                              "8081828384858687888990919293949596979899";

/* x < 10^8 as exactly 8 digits (leading zeros) into o */
static void put8(char *o, uint32_t x)
{
    uint32_t a = x / 10000, b = x - a * 10000;
    uint32_t a1 = a / 100, b1 = b / 100;
    memcpy(o, d100 + 2 * a1, 2);
    memcpy(o + 2, d100 + 2 * (a - a1 * 100), 2);
    memcpy(o + 4, d100 + 2 * b1, 2);
    memcpy(o + 6, d100 + 2 * (b - b1 * 100), 2);
}

/* the fast path: the length written into tmp, or 0 when v is outside it;
 * prec 0: the shortest that reads back, else %.{prec}g (1 <= prec <= 17) */
static int fmt_fast(char *tmp, double v, int prec)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    if (!(bits << 1)) { /* +-0: %.15g writes "0" or "-0", which read back so */
        char *o = tmp;
        if (bits)
            *o++ = '-';
        *o++ = '0';
        *o = '\0';
        return (int)(o - tmp);
    }
    int be = (int)((bits >> 52) & 0x7ff);
    if (be < 1023 - 19 || be > 1023 + 52)
        return 0;
    uint64_t m = (bits & 0xFFFFFFFFFFFFFull) | (1ull << 52);
    int s = 1075 - be; /* |v| = m 2^-s, 0 <= s <= 71 */
    /* floor(log10 |v|) or one less: floor(e2 log10 2) (78913 / 2^18 =
     * 0.30103...), corrected below */
    int e2 = be - 1023;
    int E = (e2 * 78913) >> 18;
    uint64_t q0, d17;
    u128 r0, tenk;
    for (int tries = 0;; tries++) {
        int k = 16 - E;
        if (k < 1 || k > 22 || tries > 3)
            return 0;
        tenk = pow10_128(k);
        u128 M = (u128)m * tenk;
        q0 = (uint64_t)(M >> s);
        r0 = s ? M & (((u128)1 << s) - 1) : 0;
        d17 = round_0(q0, r0, s);
        if (d17 >= p10[17])
            E++;
        else if (d17 < p10[16])
            E--;
        else
            break;
    }
    uint64_t D = d17, d;
    int p = 17;
    if (prec) { /* %.{prec}g: q0 rounded half to even at 10^(17 - prec) */
        if (prec < 17)
            D = round_j(q0, r0 == 0, p10[17 - prec]);
        p = prec;
    } else if (reads_back(100 * (d = round_j(q0, r0 == 0, 100)), q0, r0, s, tenk, m, be))
        D = d, p = 15;
    else if (reads_back(10 * (d = round_j(q0, r0 == 0, 10)), q0, r0, s, tenk, m, be))
        D = d, p = 16;
    int e10 = E;
    if (D >= p10[p]) { /* rounded up to the next power of ten */
        D /= 10;
        e10++;
    }
    /* the p digits of D (D < 10^p <= 10^17), without trailing zeros: all
     * 17 digits, zero-padded, in 32-bit pieces of 8 */
    char all[17];
    uint64_t hi = D / 100000000u;
    all[0] = (char)('0' + hi / 100000000u);
    put8(all + 1, (uint32_t)(hi % 100000000u));
    put8(all + 9, (uint32_t)(D - hi * 100000000u));
    const char *dig = all + (17 - p);
    int nd = p;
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

/* tmp[0..len] into buf when it fits, else "" (snprintf's contract: len is
 * what the full text needs) */
static int fmt_out(char *buf, size_t size, const char *tmp, int len)
{
    if ((size_t)len < size)
        memcpy(buf, tmp, (size_t)len + 1);
    else if (size > 0)
        buf[0] = '\0';
    return len;
}

int somac__fmt_double(char *buf, size_t size, double v)
{
    char tmp[SOMAC__FMT_DOUBLE_MAX];
    int len = fmt_fast(tmp, v, 0);
    return fmt_out(buf, size, tmp, len ? len : fmt_search(tmp, v));
}

int somac__fmt_double_reference(char *buf, size_t size, double v)
{
    char tmp[SOMAC__FMT_DOUBLE_MAX];
    return fmt_out(buf, size, tmp, fmt_search(tmp, v));
}

int somac_format_double(char *buf, size_t size, double v)
{
    return somac__fmt_double(buf, size, v);
}

int somac_format_g(char *buf, size_t size, double v, int prec)
{
    char tmp[SOMAC__FMT_DOUBLE_MAX];
    int len = prec >= 1 && prec <= 17 ? fmt_fast(tmp, v, prec) : 0;
    if (len)
        return fmt_out(buf, size, tmp, len);
    return snprintf(buf, size, "%.*g", prec, v);
}
