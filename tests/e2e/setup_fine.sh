#!/bin/sh
# ctest fixture set-up (tests/e2e/CMakeLists.txt): ingest → coarse → fine on the simulated tiny
# session with its nominal errors, the reference of tests/e2e/fine_robust_test.cpp; written
# under a temporary name and renamed, so a failed run leaves no folder that looks complete.
#   setup_fine.sh <hybridmap> <session> <work>
set -eu
hm=$1
session=$2
work=$3
rm -rf "$work" "$work.partial"
"$hm" ingest --session "$session" --work "$work.partial"
"$hm" coarse --work "$work.partial"
"$hm" fine --work "$work.partial"
mv "$work.partial" "$work"
