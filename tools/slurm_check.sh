#!/usr/bin/env bash
# The cluster path, run for real: starts a single-node SLURM on this machine
# (tools/slurm_local.sh; root), submits the small CI variant through
# `snakemake --profile workflow/profiles/slurm` into results/ci-slurm, and
# checks that it holds the same samples, runs and onsets as the local run in
# results/ci (run `snakemake -j2 --configfile config/ci.yaml` first; the
# wall-clock fields aside). Stops SLURM again.
#   bash tools/slurm_check.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ -f results/ci/onsets.csv ] || { echo "slurm_check: no local CI run in results/ci" >&2; exit 2; }
STATE="$(mktemp -d /tmp/quicksand-slurm.XXXXXX)"
trap 'bash tools/slurm_local.sh stop "$STATE"' EXIT
bash tools/slurm_local.sh start "$STATE"
export SLURM_CONF="$STATE/slurm.conf"
OUT=results/ci-slurm
rm -rf "$OUT"
started=$(date +%s)
snakemake --profile workflow/profiles/slurm --configfile config/ci.yaml --quiet \
  --config "results=$OUT" "report={claims: paper/claims.yaml, md: $OUT/report.md, html: $OUT/report.html}"
jobs=$(ls results/logs/slurm/*.out 2> /dev/null | wc -l)
echo "slurm_check: the CI variant through SLURM in $(( $(date +%s) - started )) s ($jobs sbatch jobs so far in results/logs/slurm)"
PYTHONPATH=analysis /usr/bin/python3 -m quicksand_analysis same-results results/ci "$OUT"
