#!/bin/sh
# ctest fixture set-up (tests/e2e/CMakeLists.txt): simulate the tiny preset, seed 7, once per
# ctest run, into a folder the chain tests share; written under a temporary name and renamed,
# so a failed simulation leaves no folder that looks complete.
#   setup_tiny.sh <hybridmap> <out>
set -eu
hm=$1
out=$2
rm -rf "$out" "$out.partial"
mkdir -p "$(dirname "$out")"
"$hm" simulate --preset tiny --seed 7 --out "$out.partial"
mv "$out.partial" "$out"
