"""Test setup: make the analysis package and the synthetic-run helpers importable."""

import os
import sys

import matplotlib

matplotlib.use("Agg")

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
for p in (os.path.join(ROOT, "analysis"), HERE):
    if p not in sys.path:
        sys.path.insert(0, p)
# The workflows the tests start run `python: python3` (the config's default):
# the interpreter running the tests, whatever else is first on PATH (a pyenv
# python3 without the analysis' packages).
_bin = os.path.dirname(sys.executable)
if os.environ.get("PATH", "").split(os.pathsep)[0] != _bin:
    os.environ["PATH"] = _bin + os.pathsep + os.environ.get("PATH", "")


import pytest  # noqa: E402


@pytest.fixture(scope="session")
def paper_files(tmp_path_factory):
    """The 12 paper-like synthetic run files (6 porosities x UTC/UPS), written once."""
    import synthetic_runs

    return synthetic_runs.paper_like_set(str(tmp_path_factory.mktemp("paper_like")))


@pytest.fixture
def analyze_files():
    """files -> list of RunAnalysis (default smoothing)."""
    from quicksand_analysis.runs.io import read_runs
    from quicksand_analysis.runs.summary import analyze_runs

    return lambda files, **kw: analyze_runs(read_runs(files), **kw)
