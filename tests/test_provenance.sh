#!/bin/sh
# CSV provenance (issue 12 item 7): every output directory with CSV files has
# provenance.json naming each of them, with the somac version (as --version
# prints it) and the full design (as the JSON of the same run records it,
# --set included); the sweep CSV header is plain column names.
somac=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
check() {
    if eval "$2"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $1"; fi
}
if ! command -v jq >/dev/null 2>&1; then
    echo "skip: jq not found"
    exit 0
fi
ver=$("$somac" --version | sed 's/^somac //')
"$somac" sweep --vary field.strength=38mT:42mT:2mT --gamma 0:90deg:45deg --set lumen.distance=70mm \
    --out "$tmp/sw" >/dev/null 2>&1
check "sweep --out exits 0" "[ $? = 0 ]"
p="$tmp/sw/provenance.json"
check "provenance.json lists sweep.csv" "jq -e '.csv == [\"sweep.csv\"]' '$p' >/dev/null"
check "somac version" "[ \"\$(jq -r .provenance.somac_version '$p')\" = '$ver' ]"
check "design as in sweep.json" "[ \"\$(jq -c .provenance.design '$p')\" = \"\$(jq -c .provenance.design '$tmp/sw/sweep.json')\" ]"
check "--set recorded" "jq -e '.provenance.design[\"lumen.distance\"] == 0.07' '$p' >/dev/null"
check "clean CSV header" "head -1 '$tmp/sw/sweep.csv' | grep -q '^field.strength \[mT\],gamma \[deg\],'"
check "solver noise at gamma 0 is 0" "grep -q '^38,0,0,0,' '$tmp/sw/sweep.csv'"
"$somac" reproduce --no-figures --out "$tmp/rp" >/dev/null 2>&1
check "reproduce exits 0" "[ $? = 0 ]"
want=$(cd "$tmp/rp" && ls *.csv | sort | tr '\n' ' ')
got=$(jq -r '.csv[]' "$tmp/rp/provenance.json" | sort | tr '\n' ' ')
check "every reproduce CSV listed ($want)" "[ -n '$want' ] && [ '$want' = '$got' ]"
echo "provenance: $pass passed, $fail failed"
[ $fail = 0 ]
