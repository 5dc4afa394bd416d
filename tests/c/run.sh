#!/usr/bin/env bash
# Builds tests/c/run_sheet.c against the release cdylib, runs `sheet` for 1 000 steps
# through the C ABI and through the Rust API, and requires the two lines to be equal;
# checks that src/ffi/lbrmt.h declares exactly the library's exported lbrmt_ symbols.
# Needs `cargo build --release` first (.ci/run does it).
set -euo pipefail
cd "$(dirname "$0")/../.."
lib=target/release
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
gcc -std=c11 -Wall -Wextra -Werror -O2 -I src/ffi tests/c/run_sheet.c -L "$lib" -llbrmt \
    -Wl,-rpath,"$PWD/$lib" -o "$work/run_sheet"
"$lib/lbrmt" cases --show sheet > "$work/sheet.toml"
c_line=$("$work/run_sheet" "$work/sheet.toml" 1000)
rust_line=$(cargo run --release -q --example abi_reference -- "$work/sheet.toml" 1000)
echo "C:    $c_line"
echo "Rust: $rust_line"
[ "$c_line" = "$rust_line" ] || { echo "the C ABI and the Rust API differ" >&2; exit 1; }
exported=$(nm -D --defined-only "$lib/liblbrmt.so" | awk '{print $3}' | grep '^lbrmt_' | sort)
declared=$(grep -oE '\blbrmt_[a-z_]+\(' src/ffi/lbrmt.h | tr -d '(' | sort -u)
[ "$exported" = "$declared" ] || {
    echo "lbrmt.h and the library's symbols differ:" >&2
    diff <(echo "$declared") <(echo "$exported") >&2
    exit 1
}
echo "C example: equal bit for bit; header declares the $(echo "$exported" | wc -l) exported symbols"
