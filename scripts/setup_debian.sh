#!/usr/bin/env bash
# Installs every Debian 12 package the project needs (run as root, or with sudo available).
# Usage: scripts/setup_debian.sh
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
PACKAGES=(
  build-essential cmake
  libcgal-dev libcgal-demo          # CGAL 5.5 headers; libcgal-demo ships CGAL's data.tar.gz (meshes/)
  libeigen3-dev libspectra-dev      # dense/sparse linear algebra, shift-invert Lanczos
  libsuitesparse-dev                # CHOLMOD / UMFPACK (optional at build time, installed here)
  libboost-dev libboost-test-dev libboost-graph-dev
  libgmp-dev libmpfr-dev
  libtbb-dev libopenmesh-dev        # optional: parallel loops, OpenMesh graph traits
  doxygen                           # the manual (CTest entry doc_doxygen)
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
