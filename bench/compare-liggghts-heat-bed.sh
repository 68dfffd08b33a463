#!/usr/bin/env bash
# Cross-check of contact conduction with LIGGGHTS 3.8 on a packed bed with a hot half
# (VALIDATION.md, PHYSICS.md §5). LIGGGHTS settles ≈ 1,070 spheres (r = 4 mm), freezes them and
# heats the x ≥ 0 half to 300 K (the rest at 100 K); it is given k/√(2π) so that its
# overlap-area flux equals the paper's Eq. 1. icedrill's heat model replays the same frozen
# bed (contacts from the overlaps in LIGGGHTS's first heat frame) and the cold half's mean
# temperature is compared over time. The last line is the largest difference in per cent of
# the initial hot–cold difference (pass: ≤ 2 %); exit status 1 when it is larger.
# Usage: bench/compare-liggghts-heat-bed.sh [build-dir]   (needs a built icedrill_engine)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
if ! command -v liggghts > /dev/null; then
  echo "liggghts is not installed (Debian package liggghts); nothing to compare"
  exit 0
fi
for lib in "$BUILD/engine/libicedrill_engine.a" "$BUILD/core/libicedrill_core.a"; do
  [ -f "$lib" ] || { echo "missing $lib: build icedrill_engine first (cmake --build $BUILD --target icedrill_engine)"; exit 2; }
done
K=${K:-200}        # W/(m·K), Eq. 1 conductivity (large, with a small c, for a fast front)
C=${C:-10}         # J/(kg·K)
EVERY=${EVERY:-1000}
NHEAT=${NHEAT:-20000}  # 0.5 s of conduction at dt = 2.5e-5 s
DT=0.000025
KL=$(awk -v k="$K" 'BEGIN { printf "%.12g", k / sqrt(2 * 3.141592653589793) }')
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
echo "LIGGGHTS: k/sqrt(2 pi) = $KL W/(m K), c = $C J/(kg K), $NHEAT heat steps"
liggghts -in "$ROOT/bench/liggghts-heat/in.hot_half" -var kl "$KL" -var cp "$C" \
  -var every "$EVERY" -var nheat "$NHEAT" > liggghts.log 2>&1 || { tail -20 liggghts.log; exit 1; }
HDF5_FLAGS=$(pkg-config --cflags --libs hdf5-serial 2> /dev/null || echo "-I/usr/include/hdf5/serial -L/usr/lib/x86_64-linux-gnu/hdf5/serial -lhdf5")
c++ -std=c++20 -O2 -fopenmp -I"$ROOT/engine/include" -I"$ROOT/core/include" -isystem /usr/include/eigen3 \
  "$ROOT/bench/liggghts-heat/bed_replay.cpp" "$BUILD/engine/libicedrill_engine.a" \
  "$BUILD/core/libicedrill_core.a" $HDF5_FLAGS -o bed_replay
./bed_replay dump.hot_half "$K" "$C" "$DT" "$EVERY"
