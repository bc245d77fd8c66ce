"""Small samples prepared by the engine for the tests that run it (the dem
CLI at build/bin/dem, isotropic 100 kPa)."""
import json
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DEM = ROOT / "build" / "bin" / "dem"


def prepare_sample(directory, diameters, counts, seed, compaction_friction=0.3, dem=DEM, name="s.h5"):
    """`dem prepare` of the given size distribution into directory/name; its path."""
    directory = Path(directory)
    cfg = directory / (Path(name).stem + "_prep.json")
    cfg.write_text(json.dumps({
        "particles": {"diameters": list(diameters), "counts": list(counts)},
        "mean_stress": 1e5, "seed": seed, "prepare": {"compaction_friction": compaction_friction},
    }))
    out = directory / name
    subprocess.run([str(dem), "prepare", str(cfg), "-o", str(out), "--quiet"], check=True, capture_output=True)
    return out
