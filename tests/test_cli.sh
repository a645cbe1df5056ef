#!/bin/sh
# Table-driven CLI test: see the header of cli_cases.txt.
# Usage: test_cli.sh SOMAC CASES DATA_DIR
set -u
somac=$1 cases=$2 data=$3
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0 n=0
have_jq=0
command -v jq >/dev/null 2>&1 && have_jq=1
while IFS= read -r line; do
    case $line in ''|'#'*) continue ;; esac
    n=$((n + 1))
    # EXIT | EXPECT | ARGS: ARGS follow the last " |", so EXPECT may hold '|'
    want=${line%%|*}
    want=${want% }
    rest=${line#*| }
    args=${rest##* |}
    args=${args# }
    expect=${rest% |*}
    args=$(printf '%s' "$args" | sed "s#@DATA@#$data#g; s#@TMP@#$tmp#g")
    eval "set -- $args"
    "$somac" "$@" >"$tmp/out" 2>"$tmp/err" </dev/null
    got=$?
    why=""
    if [ "$got" != "$want" ]; then
        why="exit $got, want $want"
    else
        case $expect in
        jq:*)
            if [ $have_jq = 1 ]; then
                jq -e "${expect#jq:}" "$tmp/out" >/dev/null 2>&1 || why="jq '${expect#jq:}' is false"
            fi ;;
        *)
            cat "$tmp/out" "$tmp/err" | grep -qF -- "$expect" || why="output lacks '$expect'" ;;
        esac
        if [ -z "$why" ] && [ "$want" != 0 ] && [ "$args" != "" ]; then
            # a failure prints nothing on stdout; under --json (issue 12) exactly
            # one JSON object {"status": "error", "error": "..."}
            case " $args " in
            *" --json "*)
                if [ $have_jq = 1 ]; then
                    jq -e -s 'length == 1 and .[0].status == "error" and (.[0].error|length) > 0' \
                        "$tmp/out" >/dev/null 2>&1 || why="failure under --json lacks the JSON error object"
                fi ;;
            *)
                [ -s "$tmp/out" ] && why="failure wrote to stdout" ;;
            esac
            [ "$(wc -l <"$tmp/err")" -eq 1 ] || why="stderr is not one line"
        fi
    fi
    if [ -z "$why" ]; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1))
        echo "FAIL: somac $args: $why"
        sed 's/^/    | /' "$tmp/err" | head -5
    fi
done <"$cases"
[ $have_jq = 1 ] || echo "note: jq not found; JSON assertions checked for exit code only"
echo "cli: $pass passed, $fail failed"
[ $fail -eq 0 ] && [ $n -gt 0 ]
