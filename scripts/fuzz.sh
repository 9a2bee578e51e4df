#!/usr/bin/env bash
# Builds the libFuzzer targets of the file readers (model, codebook, PFM, .flo, .npy,
# manifest, images) with clang, AddressSanitizer and UndefinedBehaviorSanitizer in build-fuzz/,
# and runs each for a bounded time from a seed corpus of valid files.
#
#   bash scripts/fuzz.sh [SECONDS_PER_TARGET [TARGET...]]     (default 60 s, every target)
#
# Corpora grow in build-fuzz/corpus/<target>/; a crashing, leaking or slow input is
# saved as build-fuzz/findings/<target>/crash-* (leak-*, timeout-*, oom-*) and the script
# exits non-zero. Needs clang (Debian package `clang`, with libclang-rt-14-dev).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(model_file codebook_file pfm flo npy manifest image)

command -v clang++ > /dev/null || { echo "fuzz: clang++ not found (apt-get install clang)" >&2; exit 1; }
# -Werror stays with the GCC builds: clang warns about other things in code it did not write.
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DMATCHBOOST_FUZZ=ON -DMATCHBOOST_BUILD_TESTS=OFF -DMATCHBOOST_WERROR=OFF > /dev/null
cmake --build build-fuzz -j"$(nproc)" --target matchboost_fuzzers

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
seeds=build-fuzz/seeds
rm -rf "$seeds"
./build-fuzz/fuzz/fuzz_make_seeds "$seeds"
failed=0
for t in "${targets[@]}"; do
  corpus=build-fuzz/corpus/$t findings=build-fuzz/findings/$t
  mkdir -p "$corpus" "$findings"
  echo "fuzz: $t for ${seconds} s"
  # -rss_limit_mb: an input that makes a reader allocate far beyond its size is a finding.
  if ! ./build-fuzz/fuzz/fuzz_"$t" "$corpus" "$seeds/$t" -max_total_time="$seconds" -max_len=4096 \
      -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$findings/" -print_final_stats=1 \
      > "build-fuzz/fuzz-$t.log" 2>&1; then
    echo "fuzz: $t FOUND A PROBLEM; see build-fuzz/fuzz-$t.log and $findings/" >&2
    tail -n 40 "build-fuzz/fuzz-$t.log" >&2
    failed=$((failed + 1))
  else
    grep -E "stat::number_of_executed_units|cov:" "build-fuzz/fuzz-$t.log" | tail -n 2
  fi
done
[ "$failed" -eq 0 ] || { echo "fuzz: $failed target(s) found problems" >&2; exit 1; }
echo "fuzz: no problem found in ${#targets[@]} target(s), ${seconds} s each"
