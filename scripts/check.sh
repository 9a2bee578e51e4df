#!/usr/bin/env bash
# matchboost's acceptance run on a new machine, from the bundle (scripts/bundle.sh puts
# this script at its top, beside bin/): every step under its own timeout, every
# measurement one JSON object in a JSON Lines file, a one-line verdict per step.
#
#   ./check.sh [--quick] [--out FILE] [--device N|NAME] [--left IMAGE --right IMAGE]
#
# Steps (the paper's sizes; --quick's in brackets, for a software Vulkan device):
#   devices     the Vulkan devices and the limits matchboost reads;
#   verify      every stage on the device against the CPU reference, on a generated
#               256x192 pair, 500 random stumps over the 512-word vocabularies, 32
#               disparities [96x64, 200 stumps, 16 words, 8 disparities]; fails the check
#               when a stage differs;
#   costvolume  the stereo cost volume of a KITTI-size crop (1241x376) of the pair, 128
#               candidates, 5000 stumps, 512 words: reference (on 2 rows, compared there),
#               fast CPU and Vulkan, stump evaluations/s and the kernels' GPU time
#               [320x96, 32 candidates, 500 stumps, 16 words, 4 rows];
#   crf         mean-field iterations at 450x375 with 64 labels, flat and planar, and the
#               flow CRF, reference and Vulkan [160x120, 32 labels, flow range 4];
#   endtoend    the KITTI-size crop as `matchboost stereo` computes it (stacks, volume,
#               winner-take-all), fast CPU and Vulkan, the Vulkan volume checked against
#               the CPU on its own integral images [160x96, 16 candidates, 100 stumps, and
#               the reference as well];
#   sgm         census + SGM at 128 disparities beside OpenCV's StereoSGBM [64];
#   stereo      the README's main job: Aloe at third size with the shipped model, on the
#               default path, against the ground truth (as scripts/aloe.sh).
# The images are the bundle's Aloe pair (1282x1110) unless --left/--right name others
# (e.g. a KITTI pair: its full frame is the crop). The CPU reference never runs over a
# whole paper-size volume.
#
# Output: FILE (default ./check-<host>-<UTC time>.jsonl): a header line
# {"check_run":UTC time,"version":...,"quick":B,"host":...,"kernel":...,"nvidia_smi":GPU and
# driver or "","vk_driver_files":...}, then the steps' own JSON lines, each step followed
# by {"check":STEP,"exit_status":N,"seconds":S,"timed_out":B}; the steps' text output in
# FILE's name with .log. Exit status: 0 when every step passed, 1 otherwise.
#
# The Vulkan driver is the machine's: VK_DRIVER_FILES (or VK_ICD_FILENAMES) if set, else
# the loader's usual places, and NVIDIA's container location
# /usr/local/nvidia/share/vulkan/icd.d when the usual places have no driver.
set -uo pipefail
export PATH="${PATH:-/usr/local/bin:/usr/bin:/bin}"

here="$(cd "$(dirname "$0")" && pwd)"
binary="${MATCHBOOST:-$here/bin/matchboost}"
share="$here/share/matchboost"
quick=0 out="" device="" left="$share/demo/aloeL.jpg" right="$share/demo/aloeR.jpg"
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --out) out="$2"; shift ;;
    --device) device="$2"; shift ;;
    --left) left="$2"; shift ;;
    --right) right="$2"; shift ;;
    --help|-h) sed -n '2,/^set -uo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "check.sh: unknown argument '$1' (--help lists them)" >&2; exit 2 ;;
  esac
  shift
done
[ -x "$binary" ] || { echo "check.sh: $binary is missing (run check.sh from an extracted bundle)" >&2; exit 2; }
for f in "$left" "$right" "$share/stereo-middlebury2006.mbmodel"; do
  [ -r "$f" ] || { echo "check.sh: $f is missing" >&2; exit 2; }
done

if [ -z "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" ]; then
  usual=$(ls /usr/share/vulkan/icd.d/*.json /etc/vulkan/icd.d/*.json /usr/local/share/vulkan/icd.d/*.json 2> /dev/null | head -n 1)
  nvidia=$(ls /usr/local/nvidia/share/vulkan/icd.d/*.json 2> /dev/null | head -n 1)
  if [ -z "$usual" ] && [ -n "$nvidia" ]; then export VK_DRIVER_FILES="$nvidia"; fi
fi

[ -n "$out" ] || out="check-$(hostname 2> /dev/null || echo host)-$(date -u +%Y%m%dT%H%M%SZ).jsonl"
log="${out%.jsonl}.log"
: > "$out" || { echo "check.sh: cannot write $out" >&2; exit 2; }
: > "$log"
device_args=()
[ -n "$device" ] && device_args=(--device "$device")

# `matchboost stereo`'s text as JSON: the stage times, and each method's bad-pixel rates
# from the accuracy table.
stereo_json() {
  awk '
    /^  (read|features|volume|decisions|outputs) +[0-9.]+ ms$/ { times = times sprintf(",\"%s_ms\":%s", $1, $2) }
    /^pair +method/ { for (i = 3; i <= NF; ++i) column[i] = $i; table = 1; next }
    table && NF >= 8 && $2 ~ /^[a-z_]+$/ {
      row = sprintf("{\"stereo_accuracy\":\"%s\",\"pair\":\"%s\"", $2, $1)
      for (i = 3; i <= NF && i in column; ++i) if ($i ~ /^[0-9.]+$/) row = row sprintf(",\"%s\":%s", column[i], $i)
      print row "}"
    }
    END { if (times != "") print "{\"stereo_times\":true" times "}" }'
}

failed=0
# run STEP TIMEOUT_S ARGS...: the program's JSON lines to $out, its other output and
# errors to $log, then the step's own record.
run() {
  local step="$1" limit="$2"
  shift 2
  local start end status timed_out=false
  echo "== $step: matchboost $*" >> "$log"
  start=$(date +%s.%N)
  timeout --kill-after=10 "$limit" "$binary" "$@" > "$log.step" 2>> "$log"
  status=$?
  end=$(date +%s.%N)
  grep '^{' "$log.step" >> "$out"
  [ "$step" = stereo ] && stereo_json < "$log.step" >> "$out"
  grep -v '^{' "$log.step" >> "$log"
  rm -f "$log.step"
  [ "$status" -eq 124 ] || [ "$status" -eq 137 ] && timed_out=true
  local seconds
  seconds=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.2f", b - a }')
  printf '{"check":"%s","exit_status":%d,"seconds":%s,"timed_out":%s}\n' "$step" "$status" "$seconds" "$timed_out" >> "$out"
  if [ "$status" -eq 0 ]; then
    printf '%-11s pass  %7ss\n' "$step" "$seconds"
  else
    printf '%-11s FAIL  %7ss  (exit %d%s; see %s)\n' "$step" "$seconds" "$status" "$($timed_out && echo ', timed out')" "$log"
    failed=1
  fi
}

pair=(--left "$left" --right "$right")
if [ "$quick" -eq 1 ]; then
  verify=() cv=(--cv-crop 320x96 --cv-disparities 32 --cv-stumps 500 --words 16 --cv-reference-rows 4)
  crf=(--cv-crop 160x120 --crf-labels 32 --crf-flow-range 4 --crf-flow-crop 64x48)
  e2e=(--cv-crop 160x96 --cv-disparities 16 --cv-stumps 100 --words 16)
  sgm=(--cv-crop 320x96 --sgm-disparities 64)
else
  verify=(--size 256x192 --stumps 500 --words 0 --disparities 32)
  cv=(--cv-crop 1241x376 --cv-disparities 128 --cv-stumps 5000 --words 0 --cv-reference-rows 2)
  crf=(--cv-crop 450x375 --crf-labels 64 --crf-iterations 5)
  e2e=(--cv-crop 1241x376 --cv-disparities 128 --cv-stumps 5000 --words 0 --endtoend-paths cpu,vulkan)
  sgm=(--cv-crop 1241x376 --sgm-disparities 128)
fi

# json_string TEXT: TEXT as a JSON string (backslashes, quotes and control characters escaped).
json_string() {
  printf '"%s"' "$(printf '%s' "$1" | sed 's/\\/\\\\/g; s/"/\\"/g' | tr -d '\000-\037')"
}
version=$(head -n 1 "$here/README.txt" 2> /dev/null | sed -n 's/^matchboost \([^:]*\):.*/\1/p')
gpu=$(nvidia-smi --query-gpu=name,driver_version --format=csv,noheader 2> /dev/null | head -n 1)
printf '{"check_run":%s,"version":%s,"quick":%s,"host":%s,"kernel":%s,"nvidia_smi":%s,"vk_driver_files":%s}\n' \
  "$(json_string "$(date -u +%Y-%m-%dT%H:%M:%SZ)")" "$(json_string "${version:-unknown}")" \
  "$([ "$quick" -eq 1 ] && echo true || echo false)" "$(json_string "$(hostname 2> /dev/null)")" \
  "$(json_string "$(uname -r)")" "$(json_string "$gpu")" "$(json_string "${VK_DRIVER_FILES:-}")" >> "$out"
echo "check.sh: $binary, JSON lines in $out"
run devices 30 devices --json
run verify 120 verify --json "${device_args[@]}" "${verify[@]}"
run costvolume 150 bench --json "${device_args[@]}" "${pair[@]}" --stages costvolume "${cv[@]}"
run crf 60 bench --json "${device_args[@]}" "${pair[@]}" --stages crf "${crf[@]}"
run endtoend 120 bench --json "${device_args[@]}" "${pair[@]}" --stages endtoend "${e2e[@]}"
run sgm 60 bench --json "${pair[@]}" --stages sgm "${sgm[@]}"
stereo_out="$(mktemp -d)"
run stereo 60 stereo "$share/demo/aloeL.jpg" "$share/demo/aloeR.jpg" --model "$share/stereo-middlebury2006.mbmodel" \
  "${device_args[@]}" --out "$stereo_out" --scale 0.3333333333 --max-disparity 79 --truth "$share/demo/aloeGT.png"
rm -rf "$stereo_out"

if [ "$failed" -eq 0 ]; then echo "check.sh: every step passed"; else echo "check.sh: a step failed"; fi
exit "$failed"
