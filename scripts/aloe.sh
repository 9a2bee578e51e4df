#!/usr/bin/env bash
# The main job: `matchboost stereo` on the full-size Middlebury Aloe pair that Debian's
# opencv-doc ships (1282x1110, not in any training data), with the shipped stereo model,
# downscaled to third size (the model was trained on third-size Middlebury 2005/2006),
# printing the bad-pixel rates against aloeGT.png beside census + SGM and OpenCV's
# StereoSGBM/StereoBM, regularised as `stereo` does by default (the fused SGM and the
# CRF), with the CRF's left-right check (`--crf-lrc`).
#
#   bash scripts/aloe.sh [--full-size] [more `matchboost stereo` options, e.g. --crf]
#
# Outputs in out/aloe (out/aloe-full with --full-size). Runs where `matchboost stereo`
# runs by default: on a GPU if there is one, else on the fast CPU path.
set -euo pipefail
cd "$(dirname "$0")/.."

# Transparent huge pages for glibc's large allocations (docs/benchmarks.md, "Huge pages"): the
# volumes and CRF buffers then fault in 2 MiB at a time; the same outputs, faster.
if [[ "${GLIBC_TUNABLES:-}" != *glibc.malloc.hugetlb* ]]; then
  export GLIBC_TUNABLES="${GLIBC_TUNABLES:+$GLIBC_TUNABLES:}glibc.malloc.hugetlb=1"
fi

data=/usr/share/doc/opencv-doc/examples/data
binary=./build/matchboost
model=assets/stereo-middlebury2006.mbmodel
# Aloe's largest disparity is 211 full-size pixels; the range adds the 8 px margin that
# `matchboost eval` adds to ground-truth maxima.
scale=0.3333333333 max_disparity=79 out=out/aloe
if [[ "${1:-}" == "--full-size" ]]; then
  shift
  scale=1 max_disparity=219 out=out/aloe-full
fi
for file in "$data/aloeL.jpg" "$data/aloeR.jpg" "$data/aloeGT.png"; do
  [[ -r "$file" ]] || { echo "aloe.sh: $file is missing (apt-get install opencv-doc, or scripts/install-deps.sh)" >&2; exit 1; }
done
[[ -x "$binary" ]] || { echo "aloe.sh: $binary is missing: build first (see README)" >&2; exit 1; }

# The CRF's left-right check as well (the model_crf_lrc row), unless the CRF is off.
check=(--crf-lrc)
for arg in "$@"; do [[ "$arg" == --no-crf ]] && check=(); done

exec "$binary" stereo "$data/aloeL.jpg" "$data/aloeR.jpg" --model "$model" --out "$out" \
  --scale "$scale" --max-disparity "$max_disparity" --truth "$data/aloeGT.png" "${check[@]}" "$@"
