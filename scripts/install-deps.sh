#!/usr/bin/env bash
# Installs the Debian 12 packages a job needs, if any is missing:
#   scripts/install-deps.sh run    build and run volio (./run.sh)
#   scripts/install-deps.sh test   also the test suites, the benchmarks built with
#                                  them and the peers the tests compare against (./test.sh)
# Safe to run again (it does nothing when all are there). Installs without
# recommended packages: Debian's recommendations pulled in a font cache and
# documentation that volio never uses.
set -euo pipefail
job=${1:-test}

RUN_PACKAGES=(
  cmake ninja-build g++ pkg-config     # build
  zlib1g-dev libbz2-dev                 # codecs: zlib / gzip; Nrrd bzip2
  libdcmtk-dev libopenjp2-7-dev         # DICOM (DCMTK, JPEG 2000 through OpenJPEG)
  libtiff-dev libdeflate-dev            # TIFF (libdeflate: the writer's Deflate strips)
  libpng-dev                            # PNG images of thumb and render (fast: no OIIO)
  libopenimageio-dev                    # 2-D image stacks, TIFF/EXR images of the renderer
  libssl-dev                            # libcrypto: HMAC of the remote renderer (tests: SHA-256 of voxels)
  libopenmpi-dev openmpi-bin            # volio-render-server (MPI) and its mpirun
  libosmesa6-dev libglm-dev             # the texture modes: the GL plugin (OSMesa), the camera's matrices (GLM)
)
# Not here on purpose: openimageio-tools (oiiotool, iv: no test or script uses
# them; iv brought Qt and a font cache). The MySQL/MariaDB configuration files a
# fresh install shows come with libopenimageio2.4 itself (OpenImageIO -> OpenCV
# -> GDAL -> libmariadb3): a dependency of Debian's OpenImageIO, not ours to drop.
TEST_PACKAGES=(
  libgtest-dev libbenchmark-dev         # tests and benchmarks
  clang libclang-rt-14-dev              # libFuzzer targets and their corpus replay
  dcmtk                                 # tests: dump2dcm, dcmcrle, dcmcjpls make DICOM test data
  libvolpack1-dev                       # benchmarks: VolPack, the shear-warp peer, and its brain data
  teem-apps dcm2niix                    # tests and benchmarks: teem's unu, dcm2niix (peers)
  python3-nibabel                       # tests: nibabel reads the NIfTI files volio writes
  insighttoolkit5-examples              # tests: .mha/.mhd files ITK wrote
  shared-mime-info                      # tests: update-mime-database compiles volio's MIME package
)

case "$job" in
  run)  PACKAGES=("${RUN_PACKAGES[@]}") ;;
  test) PACKAGES=("${RUN_PACKAGES[@]}" "${TEST_PACKAGES[@]}") ;;
  *) echo "usage: $0 [run|test]" >&2; exit 2 ;;
esac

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
