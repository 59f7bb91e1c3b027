#!/usr/bin/env bash
# Installs every Debian 12 package recede needs to build, run and test. Idempotent:
# packages already present are skipped by apt; nothing is downloaded outside apt.
set -euo pipefail
PKGS=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libompl-dev libfcl-dev liboctomap-dev libccd-dev
  liburdfdom-dev libtinyxml2-dev libassimp-dev libboost-dev libboost-filesystem-dev
  libsimbody-dev libyaml-cpp-dev libspdlog-dev libfmt-dev libcli11-dev
  nlohmann-json3-dev libsqlite3-dev libgtest-dev libgmock-dev libbenchmark-dev
  ompl-demos python3-matplotlib slurm-wlm munge
  clang-16 libclang-rt-16-dev llvm-16
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "recede: all ${#PKGS[@]} build dependencies present"
