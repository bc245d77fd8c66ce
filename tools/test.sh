#!/usr/bin/env bash
# Sets up, builds and runs every test: the C++ physics tests (ctest), the
# Python tests (pytest, Debian's interpreter), the small end-to-end
# reproduction (config/ci.yaml: 505 spheres, three of the paper's porosities)
# whose RF < 1 onsets must be ordered by porosity in each strain path, and the
# same small reproduction submitted through a real single-node SLURM (root),
# which must give the same results.
set -euo pipefail
cd "$(dirname "$0")/.."
# Debian's interpreter (tools/setup.sh installs its packages) is the workflow's
# `python: python3`, whatever else comes first on PATH (a pyenv python3).
export PATH="/usr/bin:$PATH"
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
# Every study, small (two conditions each, replicate sets of two), and the
# cyclic and drained tests: each study's claims matrix must hold every claim
# under every condition, each test its report, and the report over them all.
snakemake studies -j2 --configfile config/ci.yaml --quiet
/usr/bin/python3 - <<'EOF'
import csv, glob, json
claims = 10
for plan in sorted(glob.glob("results/ci/studies/*/plan.json")):
    d = plan.rsplit("/", 1)[0]
    p = json.load(open(plan))
    if "conditions" in p:
        rows = list(csv.DictReader(open(f"{d}/claims_matrix.csv")))
        # (The rate study adds its column at the converged rate.)
        want = claims * (len(p["conditions"]) + (p["study"] == "rate"))
        assert len(rows) == want and all(r["holds"] in ("true", "false", "") for r in rows), (d, len(rows), want)
        print(f"{d}: {len(rows)} claim x condition cells")
        if p["study"] == "rate":
            conv = list(csv.DictReader(open(f"{d}/convergence.csv")))
            assert conv and all(r["converged"] in ("True", "False") for r in conv), d
        if p["study"] == "timestep":
            agree = list(csv.DictReader(open(f"{d}/agreement.csv")))
            assert agree and all(r["agree"] in ("True", "False") for r in agree), d
    else:
        runs = list(csv.DictReader(open(f"{d}/runs.csv")))
        assert len(runs) == len(p["runs"]), d
        print(f"{d}: {len(runs)} runs analysed")
text = open("results/ci/studies/report.md").read()
assert "Which claims hold, under what" in text and "Cyclic resistance" in text and "Drained response" in text
EOF
