#!/bin/sh
# Every public header compiles on its own (and twice: include guards), as C11
# with -Wall -Wextra -Werror -pedantic, and the umbrella somac.h includes
# every module header.  Usage: test_headers.sh CC INCLUDE_DIR
set -u
cc=${1:?usage: test_headers.sh CC INCLUDE_DIR}
inc=${2:?usage: test_headers.sh CC INCLUDE_DIR}
fail=0 n=0
for h in "$inc"/somac.h "$inc"/somac/*.h; do
    name=${h#"$inc"/}
    n=$((n + 1))
    if ! printf '#include <%s>\n#include <%s>\nint main(void) { return 0; }\n' "$name" "$name" |
        "$cc" -std=c11 -Wall -Wextra -Werror -pedantic -fsyntax-only -I "$inc" -x c -; then
        echo "FAIL: $name does not compile alone"
        fail=1
    fi
    case $name in
    somac/*)
        grep -q "^#include \"$name\"" "$inc/somac.h" || {
            echo "FAIL: somac.h does not include $name"
            fail=1
        } ;;
    esac
done
[ $fail = 0 ] && echo "$n public headers compile alone"
exit $fail
