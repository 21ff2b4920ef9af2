#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to the default study's report:
# installs what is missing (Debian packages), builds the engine, runs configs/study.yaml.
# Extra arguments go to snakemake (e.g. --configfile configs/full.yaml).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
snakemake --cores "$(nproc)" "$@"
