"""`pip install -e analysis` works offline against Debian's packages: a fresh
virtual environment that sees the system packages, pip without an index and
without build isolation (setuptools and wheel from Debian), then the package
imported and run from outside the repository.

    /usr/bin/python3 -m pytest tests/python/test_install.py -q
"""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SYSTEM_PYTHON = Path("/usr/bin/python3")


def _venv_works() -> bool:
    probe = subprocess.run([str(SYSTEM_PYTHON), "-c", "import ensurepip, venv, setuptools, wheel"],
                           capture_output=True)
    return probe.returncode == 0


pytestmark = pytest.mark.skipif(
    not SYSTEM_PYTHON.exists() or not _venv_works(),
    reason="needs Debian's python3-venv, python3-setuptools and python3-wheel (tools/setup.sh)")


def test_editable_install_offline_in_a_fresh_venv(tmp_path):
    # A copy of what the install reads, so that the test writes nothing into the repository.
    src = tmp_path / "src"
    shutil.copytree(ROOT / "analysis", src / "analysis", ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    shutil.copy(ROOT / "VERSION", src / "VERSION")
    venv = tmp_path / "venv"
    subprocess.run([str(SYSTEM_PYTHON), "-m", "venv", "--system-site-packages", str(venv)], check=True)
    py = venv / "bin" / "python"
    install = subprocess.run(
        [str(py), "-m", "pip", "install", "--no-build-isolation", "--no-index", "--no-cache-dir",
         "--disable-pip-version-check", "-e", "analysis"],
        cwd=src, capture_output=True, text=True, timeout=300)
    assert install.returncode == 0, install.stdout + install.stderr
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    version = (ROOT / "VERSION").read_text().strip()
    probe = subprocess.run(
        [str(py), "-c", "import quicksand_analysis as q, importlib.metadata as m; "
         "print(q.__version__, m.version('quicksand-analysis'), q.__file__)"],
        cwd=elsewhere, capture_output=True, text=True, check=True, env={"PATH": "/usr/bin:/bin"})
    got, installed, where = probe.stdout.split()
    assert got == version and installed == version
    assert Path(where).is_relative_to(src / "analysis")  # the editable copy, not another
    # The console script and the module run from outside the repository.
    for cmd in ([str(venv / "bin" / "quicksand-analysis"), "--help"], [str(py), "-m", "quicksand_analysis", "--help"]):
        run = subprocess.run(cmd, cwd=elsewhere, capture_output=True, text=True, env={"PATH": "/usr/bin:/bin"})
        assert run.returncode == 0 and "check-order" in run.stdout, run.stderr


def test_version_follows_the_version_file():
    sys.path.insert(0, str(ROOT / "analysis"))
    import quicksand_analysis

    assert quicksand_analysis.__version__ == (ROOT / "VERSION").read_text().strip()
