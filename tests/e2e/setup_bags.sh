#!/bin/sh
# ctest fixture set-up (tests/e2e/CMakeLists.txt, e2e_bags): a tiny session with a tenth of the
# pulses (small bags: python3-rosbag decodes every point), also written as ROS 1 bags
# (simulate --bag), imported back. Written under a temporary name and renamed.
#   setup_bags.sh <hybridmap> <out>   → <out>/S (simulated), <out>/B (bags), <out>/I (imported)
set -eu
hm=$1
out=$2
rm -rf "$out" "$out.partial"
mkdir -p "$out.partial"
"$hm" simulate --preset tiny --seed 3 --set lidar.points_per_s=20000 --set tls.count=0 \
  --set station.count=1 --out "$out.partial/S" --bag "$out.partial/B"
stations=""
for b in "$out.partial"/B/station_*.bag; do
  s=${b##*/station_}
  stations="$stations --station ${s%.bag}=$b"
done
# shellcheck disable=SC2086
"$hm" import --bag "$out.partial/B/run.bag" $stations --rig "$out.partial/B/rig.yaml" \
  --config "$out.partial/B/import.yaml" --out "$out.partial/I"
mv "$out.partial" "$out"
