#!/usr/bin/env bash
# Installs every build and test dependency of mflm from Debian's archive (run as root).
set -euo pipefail
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
PKGS=(
  build-essential cmake pkg-config
  pocl-opencl-icd ocl-icd-opencl-dev opencl-clhpp-headers opencl-c-headers clinfo
  libglm-dev libopenmesh-dev
  libopenimageio-dev libopencv-core-dev openimageio-tools
  libtinygltf-dev libstb-dev nlohmann-json3-dev
  libdraco-dev libmeshoptimizer-dev   # compressed glTF meshes
  libcli11-dev fonts-dejavu-core
  libavcodec-dev libavformat-dev libswscale-dev libavutil-dev   # render --format mp4
  ffmpeg                       # ffprobe, to check the movies in the tests
  chromium                     # headless, to check the view page in the tests
  libgtest-dev libgmock-dev libbenchmark-dev
  libembree-dev clang          # bench_embree; scripts/fuzz.sh (libFuzzer)
  slurm-wlm munge              # the one-node Slurm cluster of the submit test
)
# npm installs three.js (the view page) and the browser tests' tools at configure time; Debian's
# only where the machine has no Node.js of its own
if ! command -v npm >/dev/null 2>&1; then PKGS+=(nodejs npm); fi
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
