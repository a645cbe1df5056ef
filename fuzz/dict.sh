#!/bin/sh
# Write the libFuzzer dictionary fuzz/somac.dict from the sources:
#     sh fuzz/dict.sh > fuzz/somac.dict
# Sections and keys come from the key table somac__keys[] in src/io/keys.c,
# units from the unit table in src/io/units.c; the CSV columns and words
# (src/io/csv.c, src/measure/measurements.c, src/spring/catalog.c) and the camera lines
# (somac_cameras_read) are listed here by hand.
set -eu
cd "$(dirname "$0")/.."
echo '# libFuzzer dictionary for the somac parsers; written by fuzz/dict.sh, do not edit.'
echo '# sections and keys (src/io/keys.c somac__keys[])'
sed -n 's/^ *{"\([a-z_]*\)", "\([a-z_]*\)", SOMAC__KEY.*/\1 \2/p' src/io/keys.c |
while read -r sec key; do
    printf 'sec_%s="[%s]"\nkey_%s_%s="%s"\nset_%s_%s="%s.%s="\n' \
        "$sec" "$sec" "$sec" "$key" "$key" "$sec" "$key" "$sec" "$key"
done | awk '!seen[$0]++'
echo '# units (src/io/units.c)'
grep -o '{"[^"]*", SOMAC_Q_' src/io/units.c | sed 's/{\("[^"]*"\).*/\1/' |
    awk '{ printf "unit_%d=%s\n", NR, $0 }'
cat <<'EOD'
unit_spaced_stiffness="N m/rad"
unit_star_stiffness="N*m/rad"
# INI syntax (inih)
ini_assign=" = "
ini_comment_semicolon="; "
ini_comment_hash="# "
ini_newline="\x0a"
ini_crlf="\x0d\x0a"
ini_bom="\xef\xbb\xbf"
# numbers
num_exp="e-5"
num_big="1e308"
num_tiny="1e-320"
num_hex="0x1p-3"
num_inf="inf"
num_nan="nan"
num_neg="-0"
# ranges (somac_axis_parse)
range_sep=":"
# CSV (src/io/csv.c, src/measure/measurements.c, src/spring/catalog.c)
csv_sep=","
csv_unit_open=" ["
csv_unit_close="]"
col_experiment="experiment"
col_angle="angle [deg]"
col_t="t"
col_trial="trial"
col_point="point"
col_x="x [mm]"
col_y="y [mm]"
col_z="z [mm]"
col_u1="u1 [px]"
col_v1="v1 [px]"
col_u2="u2 [px]"
col_v2="v2 [px]"
word_theta="theta"
word_gamma="gamma"
word_base1="base1"
word_base2="base2"
word_base3="base3"
col_id="id"
col_wire="wire [mm]"
col_outer="outer [mm]"
col_coils="coils"
col_stock="stock"
col_kc="kc [N/m]"
# cameras (somac_cameras_read)
cam_p1="P1:"
cam_p2="P2:"
cam_unit="unit:"
EOD
