#!/usr/bin/env bash
# Sets up, builds and reproduces the paper: snakemake -j2 (extra arguments are
# passed to snakemake, e.g. --configfile config/ci.yaml; a target goes first:
# tools/reproduce.sh studies --configfile config/ci.yaml).
set -euo pipefail
cd "$(dirname "$0")/.."
# Debian's interpreter (tools/setup.sh installs its packages) is the workflow's
# `python: python3`, whatever else comes first on PATH (a pyenv python3).
export PATH="/usr/bin:$PATH"
bash tools/setup.sh
bash tools/build.sh
exec snakemake -j2 "$@"
