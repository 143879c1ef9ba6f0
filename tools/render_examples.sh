#!/usr/bin/env bash
# render_examples.sh: regenerates the README pictures from examples/*.csg.
#
#   tools/render_examples.sh [BUILD_DIR] [OUT_DIR]
#
# BUILD_DIR holds the csgc binary (default build/), OUT_DIR receives one PNG
# per example (default docs/images/). Each picture uses the automatic framing
# (no camera flags), so it also shows what a plain `csgc render` gives.
# Size and samples: CSGC_EXAMPLE_SIZE (default 400x300, the README's) and
# CSGC_EXAMPLE_SPP (default 4). Pass extra render flags in CSGC_RENDER_FLAGS,
# e.g. CSGC_RENDER_FLAGS="--engine interp".
set -euo pipefail
cd "$(dirname "$0")/.."

build=${1:-build}
out=${2:-docs/images}
csgc="$build/csgc"
if [ ! -x "$csgc" ]; then
  echo "render_examples: no csgc binary at $csgc (build first: tools/setup.sh)" >&2
  exit 1
fi
mkdir -p "$out"

status=0
for src in examples/*.csg; do
  name=$(basename "$src" .csg)
  # shellcheck disable=SC2086 # CSGC_RENDER_FLAGS is a list of flags
  if "$csgc" render "$src" -o "$out/$name.png" --size "${CSGC_EXAMPLE_SIZE:-400x300}" --spp "${CSGC_EXAMPLE_SPP:-4}" --quiet ${CSGC_RENDER_FLAGS:-}; then
    echo "render_examples: $out/$name.png"
  else
    echo "render_examples: failed on $src" >&2
    status=1
  fi
done
exit $status
