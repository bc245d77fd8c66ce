#!/usr/bin/env bash
# Sets up, builds and runs every test: the C++ physics tests (ctest), the
# Python tests (pytest, Debian's interpreter), the small end-to-end
# reproduction (config/ci.yaml: 505 spheres, three of the paper's porosities)
# whose RF < 1 onsets must be ordered by porosity in each strain path, and the
# same small reproduction submitted through a real single-node SLURM (root),
# which must give the same results.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh slurm-wlm munge
bash tools/build.sh
(cd build && ctest --output-on-failure -j2)
/usr/bin/python3 -m pytest tests/python -q
rm -rf results/ci
snakemake -j2 --configfile config/ci.yaml --quiet
test -f results/ci/onset_order.ok
cat results/ci/onset_order.ok
if [ "$(id -u)" -eq 0 ]; then
  bash tools/slurm_check.sh
else
  echo "test: the SLURM check needs root (tools/slurm_check.sh); skipped"
fi
# The strain-rate study on the same samples (half the rate): reruns, onsets, report.
bash tools/rate_study.sh 2 results/ci
test -s results/ci/rate_div2/report.md
