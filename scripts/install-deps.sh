#!/usr/bin/env bash
# Installs the Debian 12 packages volio needs, if any is missing. Used by
# ./run.sh and ./test.sh; safe to run again (it does nothing when all are there).
set -euo pipefail

PACKAGES=(
  cmake ninja-build g++ pkg-config     # build
  zlib1g-dev                            # codecs: zlib / gzip
  libgtest-dev libbenchmark-dev         # tests and benchmarks
  libssl-dev                            # tests only: SHA-256 of decoded voxels
  clang libclang-rt-14-dev              # libFuzzer targets and their corpus replay
  libdcmtk-dev dcmtk libopenjp2-7-dev   # DICOM (DCMTK, JPEG 2000 through OpenJPEG); dcmtk: test data
  libtiff-dev libbz2-dev                # TIFF; Nrrd bzip2
  libopenimageio-dev openimageio-tools  # 2-D image stacks, PNG/TIFF/EXR images of the renderer
  libglm-dev libosmesa6-dev             # renderer maths, offscreen OpenGL
  libvolpack1-dev                       # benchmarks only: VolPack, the shear-warp peer, and its brain data
  teem-apps dcm2niix                    # tests and benchmarks: teem's unu, dcm2niix (peers)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "installing: ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
