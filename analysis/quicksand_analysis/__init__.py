"""quicksand_analysis: reads quicksand DEM run files and reproduces Gong (2015).

Layers, each importing only those above it in this list:

``errors``, ``atomic``, ``_version``
    the package's error type, atomic file writes, the version.
``runs``
    reading run files (``runs.io``), RF smoothing, onsets, q-curve classes,
    per-run summaries, snapshots, the porosity-order gate.
``claims``
    the paper's claims as data (``paper/claims.yaml``) and their checks.
``studies.evaluate``, ``studies.agreement``, ``loading_tests.*_analysis``
    every claim under every condition of a study; whether two conditions
    agree; the cyclic and drained runs' numbers.
``figures``, ``reports``
    the kinds of figure and of report block (the paper's Figures 1-7 and
    report, the studies', the loading tests').
``studies``, ``loading_tests``
    one module per study and per loading test, and their registries
    (``STUDIES``, ``LOADING_TESTS``), which the workflow and the CLI read.
``__main__``
    the command line: ``python3 -m quicksand_analysis --help``.
"""

from quicksand_analysis._version import read_version

__version__ = read_version()
