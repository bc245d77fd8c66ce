"""engine/.../io/ is generic file machinery (HDF5, atomic writes, checksums,
locks, JSON): it must know nothing of the engine's domain. The engine's own
file formats (samples, run series and snapshots, checkpoints) are in files/.
Every quicksand include of io/ must name io/ or one of the few generic
headers below."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
IO_DIRS = (ROOT / "engine" / "include" / "quicksand" / "io", ROOT / "engine" / "src" / "io")
GENERIC = {"quicksand/types.hpp", "quicksand/printable.hpp"}
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"', re.M)


def domain_includes(text):
    """The project headers a source includes that are not generic (a
    relative include counts: io/ names its headers from the include root)."""
    return [h for h in INCLUDE.findall(text) if not h.startswith("quicksand/io/") and h not in GENERIC]


def test_io_includes_only_generic_headers():
    files = [p for d in IO_DIRS for p in sorted(d.iterdir()) if p.suffix in (".hpp", ".cpp")]
    assert files, "no io/ sources found"
    found = {str(p.relative_to(ROOT)): domain_includes(p.read_text()) for p in files}
    bad = {k: v for k, v in found.items() if v}
    assert not bad, f"io/ includes domain headers (move the file to files/ or the include out): {bad}"


def test_the_check_sees_a_domain_include():
    assert domain_includes('#include "quicksand/system.hpp"\n#include "quicksand/io/hdf5.hpp"\n') == [
        "quicksand/system.hpp"]
    assert domain_includes('#include "quicksand/files/sample.hpp"\n') == ["quicksand/files/sample.hpp"]
    assert domain_includes('#include "quicksand/types.hpp"\n#include <vector>\n') == []
    assert domain_includes('#include "../system.hpp"\n') == ["../system.hpp"]
