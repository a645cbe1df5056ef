/* test_input.c -- units and design files: every value parsed to SI, every bad
 * input rejected with file, line and key, and nothing applied on failure. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "somac.h"
#include "testutil.h"

static char dir[] = "/tmp/somac-test-XXXXXX";

static const char *write_file(const char *name, const char *text)
{
    static char path[256];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    ck_assert_ptr_nonnull(f);
    fputs(text, f);
    fclose(f);
    return path;
}

static void q_ok(const char *text, somac_quantity q, double want)
{
    double v;
    char msg[200];
    ck_assert_msg(somac_parse_quantity(text, q, &v, msg, sizeof msg) == SOMAC_OK, "'%s': %s",
                  text, msg);
    ck_assert_msg(fabs(v - want) <= 1e-15 * fabs(want), "'%s' -> %.17g, want %.17g", text, v,
                  want);
}

static void q_bad(const char *text, somac_quantity q, const char *needle)
{
    double v = 12345;
    char msg[200] = "";
    ck_assert_int_eq(somac_parse_quantity(text, q, &v, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_msg(strstr(msg, needle) != NULL, "'%s': message '%s' lacks '%s'", text, msg, needle);
    ck_assert(v == 12345);
}

START_TEST(units)
{
    q_ok("40 mT", SOMAC_Q_FIELD, 0.040);
    q_ok("1.42 T", SOMAC_Q_FIELD, 1.42);
    q_ok("400G", SOMAC_Q_FIELD, 0.040);
    q_ok("2 mm", SOMAC_Q_LENGTH, 2e-3);
    q_ok("0.2 cm", SOMAC_Q_LENGTH, 2e-3);
    q_ok("0.002", SOMAC_Q_LENGTH, 2e-3);
    q_ok("  90 deg ", SOMAC_Q_ANGLE, M_PI / 2);
    q_ok("130deg", SOMAC_Q_ANGLE, 130 * M_PI / 180);
    q_ok("1.5708 rad", SOMAC_Q_ANGLE, 1.5708);
    q_ok("3.81e-5 N m/rad", SOMAC_Q_STIFFNESS, 3.81e-5);
    q_ok("3.81e-5 N*m/rad", SOMAC_Q_STIFFNESS, 3.81e-5);
    q_ok("0.0381 mN m/rad", SOMAC_Q_STIFFNESS, 3.81e-5);
    q_ok("200 GPa", SOMAC_Q_MODULUS, 200e9);
    q_ok("5 g", SOMAC_Q_MASS, 5e-3);
    q_bad("40 mm", SOMAC_Q_FIELD, "is a length unit; expected a magnetic field");
    q_bad("2 mT", SOMAC_Q_LENGTH, "magnetic field unit");
    q_bad("abc", SOMAC_Q_LENGTH, "not a number");
    q_bad("nan", SOMAC_Q_LENGTH, "not a finite number");
    q_bad("inf mm", SOMAC_Q_LENGTH, "not a finite number");
    q_bad("1e999", SOMAC_Q_LENGTH, "not a finite number");
    q_bad("", SOMAC_Q_LENGTH, "empty value");
    q_bad("5 furlongs", SOMAC_Q_LENGTH, "unknown unit 'furlongs'");
    q_bad("6 mm", SOMAC_Q_NUMBER, "expected a plain number");
}
END_TEST

START_TEST(good_file)
{
    const char *p = write_file("good.ini",
                               "; an SO-MAC variant\n"
                               "[magnet]\nremanence = 1.3 T\ndiameter = 1 mm\nlength = 0.15 cm\n"
                               "[spring]\nbend_radius = 3mm\ndesign_angle = 60 deg\nsegments = 3\n"
                               "stiffness = 1e-5 N m/rad, 2e-5 N m/rad, 0.03 mN m/rad\n"
                               "[field]\nstrength = 30 mT ; inline comment\nbeta = 0.5\n"
                               "[lumen]\ndistance = 5 cm\n");
    somac_design d;
    char msg[300];
    somac_design_default(&d);
    ck_assert_msg(somac_design_load(&d, p, msg, sizeof msg) == SOMAC_OK, "%s", msg);
    ck_assert(d.remanence == 1.3 && fabs(d.magnet_diameter - 1e-3) < 1e-18);
    ck_assert(fabs(d.magnet_length - 1.5e-3) < 1e-18 && fabs(d.bend_radius - 3e-3) < 1e-18);
    ck_assert(fabs(d.design_angle - M_PI / 3) < 1e-15 && d.segments == 3);
    ck_assert_int_eq(d.n_stiffness, 3);
    ck_assert(d.stiffness[0] == 1e-5 && d.stiffness[1] == 2e-5);
    ck_assert(fabs(d.stiffness[2] - 3e-5) < 1e-20);
    ck_assert(fabs(d.field - 0.03) < 1e-17 && d.beta == 0.5 && fabs(d.lumen_distance - 0.05) < 1e-17);
    ck_assert_int_eq(somac_design_check(&d, msg, sizeof msg), SOMAC_OK);
}
END_TEST

/* (file text, expected message part); every case must leave d untouched. */
static const struct {
    const char *text, *needle;
} bad_files[] = {
    {"[magnet]\ncolour = red\n", "bad.ini:2: magnet.colour: unknown key"},
    {"[magnet]\nlength = 2 mm\n[coil]\nturns = 3\n", "bad.ini:3: unknown section [coil]"},
    {"[coil]\n", "bad.ini:1: unknown section [coil]"},
    {"[magnet]\nlength = -2 mm\n", "bad.ini:2: magnet.length: -2 mm is outside (0, 100] mm"},
    {"[field]\nbeta = 95 deg\n", "bad.ini:2: field.beta: 95 deg is outside (0, 90) deg"},
    {"[field]\nbeta = 0\n", "field.beta: 0 deg is outside (0, 90) deg"},
    {"[spring]\nsegments = 1\n", "bad.ini:2: spring.segments: 1 is outside 2..32"},
    {"[spring]\nsegments = 2.5\n", "spring.segments: 2.5 is not a whole number"},
    {"[field]\nstrength = 40 mm\n", "bad.ini:2: field.strength: unit 'mm' is a length unit"},
    {"[field]\nstrength = nan\n", "field.strength: 'nan' is not a finite number"},
    {"[field]\nstrength =\n", "field.strength: empty value"},
    {"[lumen]\ndistance = 8 cm\ndistance = 9 cm\n", "bad.ini:3: lumen.distance: duplicate key (first set on line 2)"},
    {"[spring]\nstiffness = 1e-5, 2e-5\n", "bad.ini:2: spring.stiffness has 2 values but spring.segments = 6"},
    {"[spring]\nstiffness = 1e-5, -2e-5, 1, 1, 1, 1\n", "spring.stiffness: value 2:"},
    {"[spring]\nstiffness = 1e-5,,\n", "spring.stiffness: value 2: empty value"},
    /* a bare item among items with different units is ambiguous (issue 12) */
    {"[spring]\nstiffness = 1e-5, 2e-5 N m/rad, 0.03 mN m/rad, 1, 1, 1\n",
     "spring.stiffness: value 1: '1e-5' has no unit and the others mix 'Nm/rad' and 'mNm/rad'"},
    {"[spring]\nbend_radius = 0.5 mm\n", "bad.ini:2: spring.bend_radius = 0.5 mm must exceed half the magnet diameter"},
    {"strength = 40 mT\n", "bad.ini:1: key 'strength' is outside a section"},
    {"[field]\nthis line has no equals sign\n", "bad.ini:2: syntax error"},
    {"[field\n", "bad.ini:1: malformed section header"},
};

START_TEST(bad_file)
{
    const char *p = write_file("bad.ini", bad_files[_i].text);
    somac_design d, d0;
    char msg[300] = "";
    somac_design_default(&d);
    d0 = d;
    ck_assert_int_eq(somac_design_load(&d, p, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_msg(strstr(msg, bad_files[_i].needle) != NULL, "case %d: '%s' lacks '%s'", _i, msg,
                  bad_files[_i].needle);
    ck_assert_msg(memcmp(&d, &d0, sizeof d) == 0, "case %d changed the design", _i);
    ck_assert(strchr(msg, '\n') == NULL);
}
END_TEST

START_TEST(long_line_and_missing_file)
{
    char text[400] = "[field]\nstrength = 40 mT";
    size_t n = strlen(text);
    memset(text + n, ' ', 300);
    strcpy(text + n + 300, "\n");
    const char *p = write_file("long.ini", text);
    somac_design d;
    char msg[300];
    somac_design_default(&d);
    ck_assert_int_eq(somac_design_load(&d, p, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "long.ini:2: line is longer than"));
    ck_assert_int_eq(somac_design_load(&d, "/nonexistent/x.ini", msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "/nonexistent/x.ini: cannot open design file"));
}
END_TEST

START_TEST(set_assignments)
{
    somac_design d;
    char msg[300];
    somac_design_default(&d);
    ck_assert_int_eq(somac_design_set(&d, "field.strength=35mT", msg, sizeof msg), SOMAC_OK);
    ck_assert(fabs(d.field - 0.035) < 1e-17);
    ck_assert_int_eq(somac_design_set(&d, "spring.segments=4", msg, sizeof msg), SOMAC_OK);
    ck_assert_int_eq(d.segments, 4);
    ck_assert_int_eq(somac_design_set(&d, "field.colour=red", msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "field.colour: unknown key"));
    ck_assert_int_eq(somac_design_set(&d, "fieldstrength", msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "expected SECTION.KEY=VALUE"));
    ck_assert_int_eq(somac_design_set(&d, "lumen.distance=-1cm", msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "lumen.distance: -10 mm is outside"));
    ck_assert(fabs(d.lumen_distance - 0.08) < 1e-17);
}
END_TEST


/* Issue 8, item 6: the range check sits after the unit scaling, and an
 * underflow is "too small", never "not finite". */
START_TEST(units_at_the_edges)
{
    q_bad("1e300 GPa", SOMAC_Q_MODULUS, "out of range (elastic modulus: |value| <= 1e+15 Pa)");
    q_bad("1e300 kPa", SOMAC_Q_MODULUS, "out of range");
    q_bad("1e300 MPa", SOMAC_Q_MODULUS, "out of range");
    q_bad("1e300 N/mm", SOMAC_Q_SPRING_RATE, "out of range (spring rate: |value| <= 1e+12 N/m)");
    q_bad("1e300 deg", SOMAC_Q_ANGLE, "out of range (angle");
    q_bad("-1e300 mm", SOMAC_Q_LENGTH, "out of range (length");
    q_bad("1e-400", SOMAC_Q_LENGTH, "too small");
    q_bad("1e-310 m", SOMAC_Q_LENGTH, "too small");     /* a subnormal from strtod */
    q_bad("1e-306 um", SOMAC_Q_LENGTH, "too small");    /* subnormal only after scaling */
    q_bad("9e300-5", SOMAC_Q_NUMBER, "'9e300-5' is not a number");
    q_bad("1.2.3 mm", SOMAC_Q_LENGTH, "is not a number");
    double v;
    char msg[300];
    ck_assert_int_eq(somac_parse_quantity("1e-400", SOMAC_Q_LENGTH, &v, msg, sizeof msg),
                     SOMAC_EINVAL);
    ck_assert_ptr_null(strstr(msg, "finite"));
    /* the limits themselves pass, and tiny normal values (computed errors) too */
    q_ok("1e6 m", SOMAC_Q_LENGTH, 1e6);
    q_ok("1e6 GPa", SOMAC_Q_MODULUS, 1e15);
    q_ok("1e-16 mm", SOMAC_Q_LENGTH, 1e-19);
    q_ok("0 mm", SOMAC_Q_LENGTH, 0.0);
    q_bad("1.0000001e6 m", SOMAC_Q_LENGTH, "out of range");
}
END_TEST

/* Issue 8, item 12: echoed input is cut at 40 characters and escaped. */
START_TEST(sanitize)
{
    char b[SOMAC_SANITIZE_MAX];
    ck_assert_str_eq(somac_sanitize("40 mT", b, sizeof b), "40 mT");
    ck_assert_str_eq(somac_sanitize("a\001b\nc\\", b, sizeof b), "a\\x01b\\x0ac\\\\");
    ck_assert_str_eq(somac_sanitize("\xc2\xb5m", b, sizeof b), "\\xc2\\xb5m");
    char longer[61];
    memset(longer, 'x', 60);
    longer[60] = '\0';
    somac_sanitize(longer, b, sizeof b);
    ck_assert_int_eq((int)strlen(b), 40 + 3);
    ck_assert_str_eq(b + 40, "...");
    longer[40] = '\0'; /* exactly 40: shown whole */
    ck_assert_str_eq(somac_sanitize(longer, b, sizeof b), longer);
    /* forty control bytes: all escaped, nothing raw, within the buffer */
    char ctl[81];
    memset(ctl, 1, 80);
    ctl[80] = '\0';
    somac_sanitize(ctl, b, sizeof b);
    ck_assert_int_eq((int)strlen(b), 40 * 4 + 3);
    for (const char *c = b; *c; c++)
        ck_assert(*c >= 0x20 && *c < 0x7f);
    /* a message naming a bad key echoes it sanitised */
    somac_design d;
    char msg[300];
    somac_design_default(&d);
    ck_assert_int_eq(somac_design_set(&d, "field.strength=\033[2J", msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_msg(strstr(msg, "'\\x1b[2J' is not a number") != NULL, "%s", msg);
}
END_TEST

static void load_bad(const char *path, const char *needle)
{
    somac_design d, d0;
    char msg[400] = "";
    somac_design_default(&d);
    d0 = d;
    ck_assert_int_eq(somac_design_load(&d, path, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_msg(strstr(msg, needle) != NULL, "'%s' lacks '%s'", msg, needle);
    ck_assert(memcmp(&d, &d0, sizeof d) == 0);
}

/* Issue 8, items 10 and 12: NUL bytes, size, directories, BOM, indentation. */
START_TEST(file_edges)
{
    char path[300];
    /* "strength = 35 mT\0junk": the NUL is refused, naming the line */
    snprintf(path, sizeof path, "%s/nul.ini", dir);
    FILE *f = fopen(path, "wb");
    ck_assert_ptr_nonnull(f);
    fwrite("[field]\nstrength = 35 mT\0junk\n", 1, 30, f);
    fclose(f);
    load_bad(path, "nul.ini:2: NUL byte");
    load_bad("/dev/zero", "/dev/zero:1: NUL byte");
    load_bad(dir, ": is a directory");
    /* one byte over the limit, in comment lines that are each fine */
    snprintf(path, sizeof path, "%s/big.ini", dir);
    f = fopen(path, "w");
    ck_assert_ptr_nonnull(f);
    char line[64];
    memset(line, ';', 63);
    line[63] = '\n';
    size_t total = 0;
    while (total + 64 <= SOMAC_INI_MAX_BYTES) {
        fwrite(line, 1, 64, f);
        total += 64;
    }
    fputs(";\n", f); /* SOMAC_INI_MAX_BYTES is a multiple of 64: now 2 bytes over */
    fclose(f);
    load_bad(path, "larger than 1048576 bytes");
    /* a UTF-8 BOM before the first section, and indented keys */
    somac_design d;
    char msg[300];
    somac_design_default(&d);
    const char *p = write_file("bom.ini", "\xef\xbb\xbf[field]\nstrength = 35 mT\n");
    ck_assert_msg(somac_design_load(&d, p, msg, sizeof msg) == SOMAC_OK, "%s", msg);
    ck_assert(fabs(d.field - 0.035) < 1e-17);
    somac_design_default(&d);
    p = write_file("indent.ini", "[field]\n   strength = 30 mT\n\tbeta = 25 deg\n");
    ck_assert_msg(somac_design_load(&d, p, msg, sizeof msg) == SOMAC_OK, "%s", msg);
    ck_assert(fabs(d.field - 0.030) < 1e-17);
    ck_assert(fabs(d.beta - 25 * M_PI / 180) < 1e-15);
    /* an indented duplicate is named as one, on its own line */
    p = write_file("indent2.ini", "[field]\nstrength = 30 mT\n  strength = 31 mT\n");
    load_bad(p, "indent2.ini:3: field.strength: duplicate key (first set on line 2)");
    /* CSV: a BOM does not hide a '#' comment or the first header name */
    p = write_file("bom.csv", "\xef\xbb\xbf# a comment\nid,x [mm]\nA,1\n");
    somac_csv *c;
    ck_assert_msg(somac_csv_read(p, &c, msg, sizeof msg) == SOMAC_OK, "%s", msg);
    ck_assert_str_eq(somac_csv_header(c, 0), "id");
    ck_assert_int_eq(somac_csv_rows(c), 1);
    ck_assert_int_eq(somac_csv_line(c, 0), 3);
    somac_csv_free(c);
    ck_assert_int_eq(somac_csv_read("/dev/zero", &c, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "/dev/zero:1: NUL byte"));
    ck_assert_int_eq(somac_csv_read(dir, &c, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "is a directory"));
    p = write_file("nul.csv", "id,x\nA,1\nB,2\n");
    f = fopen(p, "r+b");
    fseek(f, 9, SEEK_SET); /* the 'B' of line 3 */
    fputc('\0', f);
    fclose(f);
    ck_assert_int_eq(somac_csv_read(p, &c, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_msg(strstr(msg, "nul.csv:3: NUL byte") != NULL, "%s", msg);
}
END_TEST

/* FROM:TO:STEP with units; FROM:TO only with a default step. */
START_TEST(ranges)
{
    double r[3];
    char msg[256];
    ck_assert_int_eq(somac_range_parse("1mm:1.5mm:0.05mm", SOMAC_Q_LENGTH, 0, r, msg, sizeof msg),
                     SOMAC_OK);
    ck_assert(fabs(r[0] - 1e-3) < 1e-18 && fabs(r[1] - 1.5e-3) < 1e-18 && fabs(r[2] - 5e-5) < 1e-18);
    ck_assert_int_eq(somac_range_parse("3:7", SOMAC_Q_NUMBER, 1, r, msg, sizeof msg), SOMAC_OK);
    ck_assert(r[0] == 3 && r[1] == 7 && r[2] == 1);
    /* one unit for the whole range (issue 12): a bare part takes the unit
     * the others carry; "90deg:120deg:10" is not a 10 rad step */
    ck_assert_int_eq(somac_range_parse("90:120:10deg", SOMAC_Q_ANGLE, 0, r, msg, sizeof msg),
                     SOMAC_OK);
    ck_assert(fabs(r[0] - M_PI / 2) < 1e-15 && fabs(r[1] - 2 * M_PI / 3) < 1e-15
              && fabs(r[2] - M_PI / 18) < 1e-15);
    ck_assert_int_eq(somac_range_parse("90deg:120deg:10", SOMAC_Q_ANGLE, 0, r, msg, sizeof msg),
                     SOMAC_OK);
    ck_assert(fabs(r[2] - M_PI / 18) < 1e-15);
    ck_assert_int_eq(somac_range_parse("1:1.5mm", SOMAC_Q_LENGTH, 5e-5, r, msg, sizeof msg),
                     SOMAC_OK);
    ck_assert(fabs(r[0] - 1e-3) < 1e-18 && r[2] == 5e-5);
    ck_assert_int_eq(somac_range_parse("0:2cm:5mm", SOMAC_Q_LENGTH, 0, r, msg, sizeof msg),
                     SOMAC_OK); /* each part as written; a bare 0 is 0 in any unit */
    ck_assert(r[0] == 0 && fabs(r[1] - 0.02) < 1e-17 && fabs(r[2] - 5e-3) < 1e-18);
    static const struct { const char *text; double def; const char *want; } bad[] = {
        {"1:2cm:5mm", 0, "FROM: '1' has no unit and the others mix 'cm' and 'mm'"},
        {"3:7", 0, "expected FROM:TO:STEP"},
        {"3", 1, "expected FROM:TO[:STEP]"},
        {"1:2:3:4", 1, "expected FROM:TO[:STEP]"},
        {"7:3:1", 0, "FROM (7) is greater than TO (3)"},
        {"3:7:0", 0, "STEP must be positive"},
        {"3:x:1", 0, "TO: 'x' is not a number"},
        {"1mT:2mT:1mT", 0, "FROM: unit 'mT' is a magnetic field unit"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ck_assert_int_eq(somac_range_parse(bad[i].text, SOMAC_Q_LENGTH, bad[i].def, r, msg,
                                           sizeof msg), SOMAC_EINVAL);
        ck_assert_msg(strstr(msg, bad[i].want) != NULL, "%s: %s", bad[i].text, msg);
    }
}
END_TEST

/* Comma lists: one unit for the list, per-item units, bare SI flagged. */
START_TEST(lists)
{
    double v[SOMAC_MAX_LIST];
    int n, bare[SOMAC_MAX_LIST];
    char msg[256];
    ck_assert_int_eq(somac_parse_list("1.28e-5,4.77e-5", SOMAC_Q_STIFFNESS, v, 8, &n, bare, msg,
                                      sizeof msg), SOMAC_OK);
    ck_assert(n == 2 && v[0] == 1.28e-5 && v[1] == 4.77e-5 && bare[0] && bare[1]);
    ck_assert_int_eq(somac_parse_list("12.7, 47.7 ,60.9 uN m/rad", SOMAC_Q_STIFFNESS, v, 8, &n,
                                      bare, msg, sizeof msg), SOMAC_OK);
    ck_assert(n == 3 && fabs(v[0] - 12.7e-6) < 1e-20 && fabs(v[2] - 60.9e-6) < 1e-20);
    ck_assert(!bare[0] && !bare[2]);
    ck_assert_int_eq(somac_parse_list("0.1mm, 150um", SOMAC_Q_LENGTH, v, 8, &n, NULL, msg,
                                      sizeof msg), SOMAC_OK);
    ck_assert(n == 2 && fabs(v[0] - 1e-4) < 1e-19 && fabs(v[1] - 1.5e-4) < 1e-19);
    static const struct { const char *text; int max; const char *want; } bad[] = {
        {"1,2,3", 2, "more than 2 values"},
        {"1,2", 1, "expected one value, not a list"},
        {"1mm,,2mm", 8, "value 2: empty value"},
        {"1mm,x", 8, "value 2: 'x' is not a number"},
        {"1mm,2mT", 8, "value 2: unit 'mT' is a magnetic field unit; expected a length"},
        {"1,2cm,3mm", 8, "value 1: '1' has no unit and the others mix 'cm' and 'mm'"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        ck_assert_int_eq(somac_parse_list(bad[i].text, SOMAC_Q_LENGTH, v, bad[i].max, &n, NULL,
                                          msg, sizeof msg), SOMAC_EINVAL);
        ck_assert_msg(strstr(msg, bad[i].want) != NULL, "%s: %s", bad[i].text, msg);
    }
    /* the article agrees with the quantity ("an elastic modulus") */
    ck_assert_int_eq(somac_parse_quantity("3 mm", SOMAC_Q_MODULUS, v, msg, sizeof msg),
                     SOMAC_EINVAL);
    ck_assert_msg(strstr(msg, "is a length unit; expected an elastic modulus") != NULL, "%s", msg);
    ck_assert_int_eq(somac_parse_quantity("3 GPa", SOMAC_Q_ANGLE, v, msg, sizeof msg),
                     SOMAC_EINVAL);
    ck_assert_msg(strstr(msg, "is an elastic modulus unit; expected an angle") != NULL, "%s", msg);
}
END_TEST

/* The key metadata reads the same table the design files are parsed with. */
START_TEST(key_metadata)
{
    somac_design d;
    somac_design_default(&d);
    int k = somac_key_index("field.strength");
    ck_assert_int_ge(k, 0);
    somac_key_info ki;
    ck_assert_int_eq(somac_key_info_of(k, &ki), SOMAC_OK);
    ck_assert_str_eq(ki.section, "field");
    ck_assert_str_eq(ki.name, "strength");
    ck_assert_str_eq(ki.unit, "mT");
    ck_assert(ki.scale == 1e3 && ki.real && ki.quantity == SOMAC_Q_FIELD);
    ck_assert(somac_key_value(&d, k) == d.field);
    ck_assert(somac_key_value(&d, somac_key_index("lumen.distance")) == d.lumen_distance);
    ck_assert(isnan(somac_key_value(&d, somac_key_index("spring.segments"))));
    ck_assert_int_eq(somac_key_index("field.colour"), -1);
    ck_assert_int_eq(somac_key_index("field"), -1);
    ck_assert_int_eq(somac_key_info_of(somac_key_count(), &ki), SOMAC_EINVAL);
    /* every key's range admits --set of its own default (the table agrees with itself) */
    for (int i = 0; i < somac_key_count(); i++) {
        ck_assert_int_eq(somac_key_info_of(i, &ki), SOMAC_OK);
        char name[80];
        snprintf(name, sizeof name, "%s.%s", ki.section, ki.name);
        ck_assert_int_eq(somac_key_index(name), i);
        if (ki.real) {
            double v = somac_key_value(&d, i);
            ck_assert_msg(v > ki.lo && (ki.hi_open ? v < ki.hi : v <= ki.hi), "%s", name);
        }
    }
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("input");
    TCase *tc = tcase_create("input");
    tcase_add_test(tc, units);
    tcase_add_test(tc, good_file);
    tcase_add_loop_test(tc, bad_file, 0, (int)(sizeof bad_files / sizeof bad_files[0]));
    tcase_add_test(tc, long_line_and_missing_file);
    tcase_add_test(tc, set_assignments);
    tcase_add_test(tc, units_at_the_edges);
    tcase_add_test(tc, sanitize);
    tcase_add_test(tc, file_edges);
    tcase_add_test(tc, ranges);
    tcase_add_test(tc, lists);
    tcase_add_test(tc, key_metadata);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return test_run_in_tmpdir(suite(), dir);
}
