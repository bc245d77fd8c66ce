"""The release files agree with each other: one version (VERSION) in
CITATION.cff, CHANGELOG.md and the analysis package; one licence (LICENSE,
BSD-3-Clause) in CITATION.cff and analysis/pyproject.toml; the citation names
the software and Gong (2015).

    /usr/bin/python3 -m pytest tests/python/test_release_files.py -q
"""

import re
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
VERSION = (ROOT / "VERSION").read_text().strip()


def test_version_is_semantic():
    assert re.fullmatch(r"\d+\.\d+\.\d+", VERSION), VERSION


def test_citation_cites_the_software_at_this_version_and_gong_2015():
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "software"
    assert str(cff["version"]) == VERSION
    assert cff["license"] == "BSD-3-Clause"
    assert cff["authors"] and "quicksand" in cff["title"]
    (gong,) = [r for r in cff["references"] if r["authors"][0].get("family-names") == "Gong"]
    assert gong["year"] == 2015 and gong["journal"] == "Journal of Applied Mathematics and Physics"
    assert (gong["volume"], gong["start"], gong["end"]) == (3, 1003, 1009)
    assert "Undrained Triaxial Compression and Plane Strain" in gong["title"]


def test_one_licence():
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("BSD 3-Clause License") and "the quicksand developers" in text
    assert 'license = {text = "BSD-3-Clause"}' in (ROOT / "analysis" / "pyproject.toml").read_text()


def test_the_changelog_has_this_version():
    assert re.search(rf"^## {re.escape(VERSION)}\b", (ROOT / "CHANGELOG.md").read_text(), flags=re.M)
