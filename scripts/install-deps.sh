#!/usr/bin/env bash
# Installs matchboost's build and run dependencies from Debian 12 packages.
# Idempotent: packages already present are left as they are; safe to run repeatedly.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  mesa-vulkan-drivers      # lavapipe, the software Vulkan device used without a GPU
  libvulkan-dev            # Vulkan loader and headers
  vulkan-validationlayers  # VK_LAYER_KHRONOS_validation, enabled by the tests
  glslang-tools            # glslangValidator: GLSL compute shaders -> SPIR-V at build time
  libeigen3-dev
  libopencv-dev            # core, imgproc (features); imgcodecs for the tests only
  libpng-dev libjpeg62-turbo-dev  # the program's image files (host/io/image_file.hpp)
  libopencv-calib3d-dev libopencv-video-dev  # StereoSGBM/StereoBM, DIS flow: the eval baselines (in libopencv-dev too)
  libgtest-dev
  opencv-doc               # carries the full-size Middlebury Aloe pair, the shipped demo input
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages (${missing[*]}); run this script as root" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
