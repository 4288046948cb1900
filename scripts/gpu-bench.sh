#!/usr/bin/env bash
# The GPU solver's benchmark on a machine with a GPU and a Vulkan driver (issue 25, item 4):
# builds repose without Bevy (`--no-default-features --features gpu`, ~5 min on 16 cores),
# runs `repose bench --solver gpu` (the RPθ cases and dam breaks up to 4096²) and, for the
# same table's CPU rows, `repose bench --only RP` on the same machine.
#
#   scripts/gpu-bench.sh [--quick]         # build here and run here
#   scripts/gpu-bench.sh --run-only BIN    # run a repose binary built elsewhere
#
# Where the machine has the NVIDIA driver but no Vulkan loader (`ldconfig -p | grep
# libvulkan` prints nothing), unpack the loader's package first: fetch it on a machine with
# apt (`apt-get download libvulkan1`) into .gl/ and run this script with GL_DEBS=.gl; it
# unpacks them and, where no ICD is found, points Vulkan at NVIDIA's.
set -euo pipefail
cd "$(dirname "$0")/.."
quick=""
bin=""
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick="--quick" ;;
    --run-only) bin="$2"; shift ;;
    *) echo "usage: $0 [--quick] [--run-only BIN]" >&2; exit 2 ;;
  esac
  shift
done
if [ -n "${GL_DEBS:-}" ]; then
  for f in "$GL_DEBS"/*.deb; do dpkg -x "$f" /; done
  ldconfig
  icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
  if [ -f "$icd" ] && [ -z "${VK_DRIVER_FILES:-}" ]; then export VK_DRIVER_FILES="$icd"; fi
fi
if [ -z "$bin" ]; then
  export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/repose-target}"
  cargo build --release --no-default-features --features gpu
  bin="$CARGO_TARGET_DIR/release/repose"
fi
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv || true
echo "== GPU solver"
"$bin" bench --solver gpu $quick
echo "== CPU solver, RPθ cases, same machine"
"$bin" bench $quick --only RP
