#!/usr/bin/env bash
# setup.sh: installs what is missing (Debian 12, as root), then configures and
# builds csgc in build/. A second run installs nothing and rebuilds only what
# changed.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake ninja-build g++ pkg-config
  llvm-19-dev clang-19 libzstd-dev zlib1g-dev libxml2-dev libedit-dev
  libfmt-dev libtbb-dev libopenimageio-dev libcli11-dev nlohmann-json3-dev catch2
  openscad python3-matplotlib povray libembree-dev libjemalloc-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

if [ ! -f build/build.ninja ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >&2
fi
ninja -C build >&2
