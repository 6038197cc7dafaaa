#!/bin/sh
# ctest fixture set-up: the whole Make chain (pipeline/session.mk, every stage of ALL_STAGES)
# on the simulated tiny session, from an empty work dir.
#   setup_chain.sh <source dir> <hybridmap> <session> <work>
set -eu
src=$1
hm=$2
session=$3
work=$4
rm -rf "$work"
make --no-print-directory -f "$src/pipeline/session.mk" run HM="$hm" SESSION="$session" \
  WORK="$work"
