"""One version, named with its build: `dem --version` prints the release of
the top-level VERSION file, the commit the binary was built from (what `git
describe --tags --always --dirty` prints in the checkout), the build type
and the SIMD level; every file the engine writes carries the plain release
(engine_version, what programs compare) and that whole line (engine_build)."""
import json
import os
import re
import shutil
import subprocess

import h5py
import pytest

from engine_samples import DEM, ROOT, prepare_sample

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")

LINE = re.compile(r"quicksand (?P<release>\S+) \((?P<commit>[^,]+), (?P<build_type>[^,]+), "
                  r"(?P<simd>avx512|avx2|baseline)\)")


def version_line():
    r = subprocess.run([str(DEM), "--version"], capture_output=True, text=True, check=True)
    return r.stdout.strip()


def parsed():
    line = version_line()
    m = LINE.fullmatch(line)
    assert m, f"dem --version printed {line!r}"
    return m


def cache():
    path = ROOT / "build" / "CMakeCache.txt"
    entries = {}
    if path.exists():
        for row in path.read_text().splitlines():
            m = re.match(r"([A-Za-z0-9_]+):[A-Z]+=(.*)", row)
            if m:
                entries[m.group(1)] = m.group(2)
    return entries


def test_release_is_the_version_file():
    assert parsed()["release"] == (ROOT / "VERSION").read_text().strip()


def test_commit_is_what_git_describe_prints():
    if not (ROOT / ".git").exists():
        assert parsed()["commit"] == "unknown"
        return
    described = subprocess.run(["git", "describe", "--tags", "--always", "--dirty"], cwd=ROOT,
                               capture_output=True, text=True, check=True).stdout.strip()
    # (A binary older than the checkout's last commit or edit names the
    # state it was built from: rebuild before this test.)
    assert parsed()["commit"] == described, \
        f"build/bin/dem was built from {parsed()['commit']}, the checkout is {described}: rebuild build/"


@pytest.mark.skipif(not cache(), reason="build/ has no CMakeCache.txt")
def test_build_type_and_simd_level_are_the_builds():
    entries = cache()
    m = parsed()
    assert m["build_type"] == entries.get("CMAKE_BUILD_TYPE")
    if entries.get("QUICKSAND_NATIVE") == "ON":
        pytest.skip("a -march=native build: its SIMD level is the machine's")
    on = lambda key: entries.get(key) in ("1", "ON", "TRUE")  # noqa: E731
    if on("QUICKSAND_AVX2") and on("QUICKSAND_HAVE_AVX2") and on("QUICKSAND_AVX512") and on("QUICKSAND_HAVE_AVX512"):
        expected = "avx512"
    elif on("QUICKSAND_AVX2") and on("QUICKSAND_HAVE_AVX2"):
        expected = "avx2"
    else:
        expected = "baseline"
    assert m["simd"] == expected


def test_files_carry_the_release_and_the_build(tmp_path):
    sample = prepare_sample(tmp_path, [0.28e-3, 0.30e-3], [40, 40], seed=5)
    cfg = tmp_path / "run.json"
    cfg.write_text(json.dumps({"control": {"type": "strain_rate", "rates": [1e-4, -5e-5, -5e-5]},
                               "stop": {"steps": 20}, "output": {"every_steps": 10}}))
    run = tmp_path / "run.h5"
    subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(run), "--quiet"],
                   check=True, capture_output=True)
    release, line = parsed()["release"], version_line()
    with h5py.File(sample, "r") as s, h5py.File(run, "r") as r:
        for where in (s, r, r["final"]):
            assert where.attrs["engine_version"] == release, where.name
            assert where.attrs["engine_build"] == line, where.name


SCRIPT = ROOT / "engine" / "cmake" / "build_info.cmake"


def captured(source, header):
    """What the build's script writes into `header` for the checkout `source`."""
    subprocess.run(["cmake", f"-DSOURCE_DIR={source}", f"-DOUTPUT={header}", "-P", str(SCRIPT)], check=True,
                   capture_output=True)
    m = re.search(r'#define QUICKSAND_GIT_DESCRIBE "(.*)"', header.read_text())
    assert m, header.read_text()
    return m.group(1)


@pytest.mark.skipif(not shutil.which("git") or not shutil.which("cmake"), reason="needs git and cmake")
def test_the_build_captures_git_describe_and_rewrites_only_on_change(tmp_path):
    """The script the build runs every time: git describe's text in a fresh
    repository, tagged or not, clean or dirty (without describe's index
    lock); "unknown" outside git; the header untouched when nothing changed."""
    repo, header = tmp_path / "repo", tmp_path / "build_info.hpp"
    repo.mkdir()
    git = lambda *a: subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *a], cwd=repo,  # noqa: E731
                                    check=True, capture_output=True, text=True).stdout.strip()
    described = lambda: git("describe", "--tags", "--always", "--dirty")  # noqa: E731
    git("init", "-q")
    (repo / "f").write_text("a\n")
    git("add", "f")
    git("commit", "-q", "-m", "one")
    assert captured(repo, header) == described() and "dirty" not in described()
    before = header.stat().st_mtime_ns
    os.utime(repo / "f")  # (a touched file is not a changed one)
    assert captured(repo, header) == described()
    assert header.stat().st_mtime_ns == before, "rewritten without a change: every build would recompile"
    (repo / "f").write_text("b\n")
    assert captured(repo, header) == described() and described().endswith("-dirty")
    git("commit", "-q", "-am", "two")
    git("tag", "v9.8.7")
    assert captured(repo, header) == described() == "v9.8.7"
    (repo / "f").write_text("c\n")
    git("add", "f")  # staged only
    assert captured(repo, header) == described() == "v9.8.7-dirty"
    plain = tmp_path / "plain"
    plain.mkdir()
    assert captured(plain, header) == "unknown"
