"""The version: the repository's top-level VERSION file (one version for the
engine and the analysis), else the installed distribution's metadata (a copy
installed away from the repository)."""

import os

DISTRIBUTION = "quicksand-analysis"


def read_version() -> str:
    here = os.path.dirname(os.path.abspath(__file__))
    path = os.path.join(here, os.pardir, os.pardir, "VERSION")
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read().strip()
        if text:
            return text
    except OSError:
        pass
    try:
        from importlib.metadata import PackageNotFoundError, version
    except ImportError:  # (Python < 3.8)
        return "unknown"
    try:
        return version(DISTRIBUTION)
    except PackageNotFoundError:
        return "unknown"
