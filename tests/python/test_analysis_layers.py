"""The analysis package's imports run downward only: run files are read
below the claims, the claims below the studies' and loading tests'
evaluation, that below the figures and reports, and those below the study
and loading-test modules (which compose them) and the command line. A
module importing one above it (at the top or inside a function) fails here."""

import ast
import os

import pytest

PKG = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                   "analysis", "quicksand_analysis")

LAYERS = (
    ("errors", "atomic", "_version", "lazy"),
    ("runs", "same_results"),
    ("claims",),
    ("studies.evaluate", "studies.agreement", "loading_tests.cyclic_analysis", "loading_tests.drained_analysis"),
    ("figures", "reports"),
    ("studies", "loading_tests"),  # the registries and the study and loading-test modules
    ("__main__", "__init__"),
)


def layer(module):
    """The layer of a dotted module name under the package (the longest listed prefix wins)."""
    best = None
    for k, names in enumerate(LAYERS):
        for name in names:
            if (module == name or module.startswith(name + ".")) and (best is None or len(name) > len(best[1])):
                best = (k, name)
    assert best is not None, f"{module}: in no layer of test_analysis_layers.LAYERS"
    return best[0]


def modules():
    for d, _, names in os.walk(PKG):
        for n in names:
            if n.endswith(".py"):
                rel = os.path.relpath(os.path.join(d, n), PKG)[:-3].replace(os.sep, ".")
                yield (rel[: -len(".__init__")] if rel.endswith(".__init__") else rel), os.path.join(d, n)


def imported(path):
    tree = ast.parse(open(path, encoding="utf-8").read())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("quicksand_analysis"):
            base = node.module[len("quicksand_analysis"):].lstrip(".")
            if base:
                yield base
            else:  # from quicksand_analysis import X (__version__: the package's _version)
                yield from ("_version" if a.name == "__version__" else a.name for a in node.names)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("quicksand_analysis."):
                    yield a.name[len("quicksand_analysis."):]


@pytest.mark.parametrize("module, path", sorted(modules()))
def test_imports_run_downward(module, path):
    mine = layer(module)
    upward = [m for m in imported(path) if layer(m) > mine]
    assert not upward, f"{module} (layer {mine}) imports {upward} from above it"


def test_the_check_sees_an_import_from_above(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("def f():\n    from quicksand_analysis.studies import STUDIES\n")
    assert [m for m in imported(str(bad)) if layer(m) > layer("figures.studies")] == ["studies"]
