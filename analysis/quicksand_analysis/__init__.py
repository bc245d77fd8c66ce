"""quicksand_analysis: reads quicksand DEM run files and reproduces Gong (2015).

Pipeline: ``io`` (run files -> DataFrames) -> ``summary`` (per-run onsets of
RF < 1 via ``onsets`` and q-curve classes via ``classify``) -> ``figures``,
``claims`` (the paper's claims as data, ``paper/claims.yaml``), ``report``.
``order_check`` is the porosity-ordering gate the workflow runs. Snapshots
(``snapshots``) are drawn by ``force_chains`` (PNG, also in the report) and
exported for ParaView by ``xdmf``.
Command line: ``python3 -m quicksand_analysis --help``.
"""

from ._version import read_version

__version__ = read_version()
