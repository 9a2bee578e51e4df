#!/usr/bin/env bash
# The whole test suite built with AddressSanitizer and UndefinedBehaviorSanitizer (GCC),
# in build-asan/, separate from the normal build. Any report fails the test that made
# it (-fno-sanitize-recover=all, halt_on_error). CI runs it after scripts/test.sh.
#
# Leaks: Vulkan's loader, the drivers, the validation layer and Mesa's LLVM keep memory
# they never free; scripts/lsan-mesa.supp suppresses leaks allocated inside those
# libraries only, so a leak of ours is still reported.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
jobs="$(nproc)"
flags="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
# Warnings are errors in the normal build (scripts/test.sh); not here, where GCC 12's flow
# analysis under -fsanitize=address warns falsely inside libstdc++ (-Wmaybe-uninitialized
# in <regex>).
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMATCHBOOST_WERROR=OFF \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined"
cmake --build build-asan -j"$jobs"
built=$(date +%s)

export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan-mesa.supp:print_suppressions=0"
# lavapipe allocates once per process in a pthread_once inside vkCreateInstance and keeps
# the pointer in its own static data; the loader dlcloses the driver with the instance,
# so at exit that memory looks leaked from an "<unknown module>" that no suppression can
# name. Preloading the driver keeps it mapped: the memory stays reachable (no report) and
# anything it does leak has a named module. The driver exports only vk_icd* entry
# points, so preloading it interposes nothing; it comes before ASan's runtime in the
# library list, which ASan accepts with verify_asan_link_order=0 (its malloc still wins:
# the driver defines none).
lavapipe=$(ls /usr/lib/*/libvulkan_lvp.so 2> /dev/null | head -n 1)
if [ -n "$lavapipe" ]; then
  export LD_PRELOAD="$lavapipe${LD_PRELOAD:+ $LD_PRELOAD}"
  ASAN_OPTIONS="$ASAN_OPTIONS:verify_asan_link_order=0"
fi
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Excluded (scripts/test.sh runs each in the normal build):
# - Bundle.*: they package the program and run it in an empty environment; an ASan
#   program is not what a bundle ships, and without this script's LD_PRELOAD and
#   suppressions there the drivers' leaks would be reported as its own.
# and, only because it is prohibitively slow under ASan:
# - RepresentationStackTest.KittiSizeBoxSumsEqualBruteForce: all four descriptors, soft
#   assignment and the stack of a 1241 x 376 image, then brute-force box sums; 332 s under
#   ASan on the 2-core development machine and past CTest's 600 s limit when it was
#   loaded. Its point is the split into device limits at KITTI size; the same code under
#   ASan runs at smaller sizes in the other RepresentationStackTest and IntegralEquivalence
#   tests.
excluded='^RepresentationStackTest\.KittiSizeBoxSumsEqualBruteForce$|^Bundle\.'
ctest --test-dir build-asan --output-on-failure -j"$jobs" -E "$excluded"
end=$(date +%s)
echo "sanitizers: build $((built - start)) s, tests $((end - built)) s, total $((end - start)) s"
