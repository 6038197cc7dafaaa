#!/bin/sh
# import throughput (MB of bag per second) on a Mid-360-rate run written by
# tests/support/make_bags.py --bench-seconds (200 000 points/s CustomMsg, IMU 200 Hz, 1 image/s),
# against python3-rosbag only reading and deserializing the same bag.
#   sh bench/import_bench.sh BUILD_DIR [SECONDS]      (default 20 s of recording, ~78 MB)
# Prints wall and CPU (user + sys) seconds per run; on a loaded machine the CPU figure is the
# one to compare.
set -eu
build=$1
seconds=${2:-20}
src=$(cd "$(dirname "$0")/.." && pwd)
dir=$(mktemp -d /tmp/import-bench-XXXXXX)
trap 'rm -rf "$dir"' EXIT
/usr/bin/python3 "$src/tests/support/make_bags.py" --out "$dir" --bench-seconds "$seconds"
bag="$dir/bench_run.bag"
mb=$(stat -c %s "$bag" | awk '{printf "%.1f", $1 / 1e6}')
echo "bag: $mb MB ($seconds s of recording)"
for i in 1 2 3; do
  rm -rf "$dir/S"
  /usr/bin/time -f "%e %U %S" -o "$dir/t" "$build/hybridmap" import --bag "$bag" \
    --rig "$src/tests/data/bag/rig.yaml" --out "$dir/S" 2>/dev/null
  awk -v mb="$mb" '{printf "import run %d: wall %.2f s (%.1f MB/s), cpu %.2f s (%.1f MB/s)\n", \
    '"$i"', $1, mb / $1, $2 + $3, mb / ($2 + $3)}' "$dir/t"
done
/usr/bin/time -f "%e %U %S" -o "$dir/t" /usr/bin/python3 "$src/bench/rosbag_read_baseline.py" \
  "$bag" > /dev/null
awk -v mb="$mb" '{printf "python3-rosbag read+deserialize: wall %.2f s (%.1f MB/s), cpu %.2f s (%.1f MB/s)\n", \
  $1, mb / $1, $2 + $3, mb / ($2 + $3)}' "$dir/t"
