#!/usr/bin/env bash
# Makes the relocatable bundle: dist/matchboost-<version>-linux-x86_64/ and its .tar.gz.
# It runs where only a Vulkan driver is (a GPU node, a container): bin/matchboost finds
# lib/ through its RPATH ($ORIGIN/../lib), lib/ holds every shared library the program
# needs beyond the C and C++ runtime (glibc, libstdc++, libgcc_s), the Vulkan loader
# included; the driver is the machine's. share/matchboost/ holds the shipped models and
# vocabularies and the Aloe demo pair, check.sh the acceptance run. Built on Debian 12, it
# needs glibc 2.35 and GCC 12's libstdc++ or newer (Ubuntu 22.04 and 24.04, ...).
#
#   bash scripts/bundle.sh [--build-dir DIR] [--out DIR]
#
# Without --build-dir, configures and builds build-bundle/ (Release, no tests); with it,
# bundles the program already built in DIR as it is. --out: where the bundle goes
# (default dist/). Refuses a bundle over 48 MiB. Nothing half-made is left under the
# final names: the folder and the tarball are made beside them and renamed.
set -euo pipefail
cd "$(dirname "$0")/.."
build="" out=dist
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build="$2"; shift ;;
    --out) out="$2"; shift ;;
    *) echo "bundle.sh: unknown argument '$1' (--build-dir DIR, --out DIR)" >&2; exit 2 ;;
  esac
  shift
done
limit_mib=48
demo=/usr/share/doc/opencv-doc/examples/data
for f in aloeL.jpg aloeR.jpg aloeGT.png; do
  [ -r "$demo/$f" ] || { echo "bundle.sh: $demo/$f is missing (apt-get install opencv-doc, or scripts/install-deps.sh)" >&2; exit 1; }
done

version=$(sed -n 's/^project(matchboost VERSION \([0-9.]*\).*/\1/p' CMakeLists.txt)
name="matchboost-$version-linux-$(uname -m)"
if [ -z "$build" ]; then
  build=build-bundle
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DMATCHBOOST_BUILD_TESTS=OFF > /dev/null
  cmake --build "$build" -j"$(nproc)" --target matchboost
fi
[ -x "$build/matchboost" ] || { echo "bundle.sh: $build/matchboost is missing: build it first" >&2; exit 1; }

mkdir -p "$out"
staging="$out/.$name.partial"
rm -rf "$staging"
cmake --install "$build" --prefix "$staging" --strip > /dev/null
mkdir -p "$staging/share/matchboost/demo"
cp "$demo/aloeL.jpg" "$demo/aloeR.jpg" "$demo/aloeGT.png" "$staging/share/matchboost/demo/"
cat > "$staging/README.txt" << EOF
matchboost $version: learned matching costs (stereo, optical flow, change) on Vulkan compute.

  bin/matchboost --help          the commands
  bin/matchboost devices         the Vulkan devices it sees
  ./check.sh [--quick]           the acceptance run: devices, verify, bench, the main job

It needs only a Vulkan driver (an ICD): NVIDIA's, or Mesa's lavapipe. The loader in lib/
finds it in the usual places (/usr/share/vulkan/icd.d, /etc/vulkan/icd.d), or where
VK_DRIVER_FILES names it. share/matchboost/: the shipped models and vocabularies, and
the Middlebury Aloe pair (from Debian's opencv-doc) the main job and check.sh use.
EOF

bytes=$(du -sb "$staging" | cut -f1)
if [ "$bytes" -gt $((limit_mib * 1024 * 1024)) ]; then
  echo "bundle.sh: the bundle is $((bytes / 1024 / 1024)) MiB, over the $limit_mib MiB limit" >&2
  rm -rf "$staging"
  exit 1
fi
rm -rf "${out:?}/$name"
mv "$staging" "$out/$name"
tar -C "$out" -czf "$out/.$name.tar.gz.partial" "$name"
mv "$out/.$name.tar.gz.partial" "$out/$name.tar.gz"
libraries=$(find "$out/$name/lib" -type f | wc -l)
echo "bundle.sh: $out/$name ($(awk -v b="$bytes" 'BEGIN { printf "%.1f", b / 1048576 }') MiB, $libraries libraries)" \
  "and $out/$name.tar.gz ($(du -b "$out/$name.tar.gz" | awk '{ printf "%.1f", $1 / 1048576 }') MiB)"
