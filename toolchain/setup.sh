#!/usr/bin/env bash
# Installs every Debian package that the build, the tests and the tools need.
# Idempotent: when everything is present it returns in well under a second.
set -euo pipefail

PACKAGES=(
  # build
  cmake ninja-build g++ clang libclang-rt-14-dev pkg-config clang-format clang-tidy
  # libraries
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev libboost-dev
  libeigen3-dev libode-dev libyaml-cpp-dev libpng-dev libsystemd-dev
  # CAN and timing tools used by tests and scripts
  can-utils rt-tests user-mode-linux kmod iproute2 tshark python3 python3-canmatrix
  # plots
  gnuplot-nox
  # SVG to PNG for marca seqdiag --png
  librsvg2-bin
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}\n' "$p" 2>/dev/null | grep -q '^install ok installed$'; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "toolchain/setup.sh: installing ${missing[*]}" >&2
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
# tshark asks whether non-root users may capture; the answer does not matter here.
echo "wireshark-common wireshark-common/install-setuid boolean false" | $SUDO debconf-set-selections || true
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
