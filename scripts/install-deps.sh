#!/usr/bin/env bash
# Installs what is missing, from Debian 12's packages only (needs root or sudo).
set -euo pipefail
packages=(build-essential cmake git pkg-config libhdf5-dev libyaml-cpp-dev libspdlog-dev libcli11-dev
          nlohmann-json3-dev
          libgtest-dev googletest python3-h5py python3-numpy python3-scipy python3-matplotlib python3-pytest
          python3-yaml python3-jsonschema python3-jinja2 python3-pyflakes snakemake chromium
          slurm-wlm munge clang-14 clang-format-14 libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
