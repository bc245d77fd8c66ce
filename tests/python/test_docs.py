"""The documentation names what the files hold: every top-level key of the
workflow schema in config/README.md's key table, and the README's commands
in the target-first form.

    /usr/bin/python3 -m pytest tests/python/test_docs.py -q
"""

import re
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]


def test_every_top_level_schema_key_is_in_the_config_readme():
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    text = (ROOT / "config" / "README.md").read_text()
    text = text.split("## Every top-level key", 1)[1].split("\n## ", 1)[0]
    table = re.findall(r"^\| `([a-z_]+)` \|", text, flags=re.M)
    missing = [key for key in schema["properties"] if key not in table]
    assert not missing, f"config/README.md's key table lacks {missing}"
    extra = [key for key in table if key not in schema["properties"]]
    assert not extra, f"config/README.md's key table names keys the schema does not have: {extra}"


def test_no_doc_example_puts_a_target_after_configfile():
    """`snakemake ... --configfile FILE TARGET` reads TARGET as a config file."""
    targets = re.findall(r"^rule (\w+):", (ROOT / "workflow" / "Snakefile").read_text(), flags=re.M)
    files = [ROOT / "README.md", *(ROOT / "config").glob("*"), *(ROOT / "docs").glob("*.md"),
             ROOT / "analysis" / "README.md", ROOT / "workflow" / "Snakefile", *(ROOT / "tools").glob("*.sh"),
             *(ROOT / "workflow" / "rules").glob("*.smk")]
    bad = []
    for f in files:
        for line in f.read_text().splitlines():
            m = re.search(r"--configfile\s+\S+\s+(.*)", line)
            if m and "--" not in m.group(1).split("#")[0].split():
                words = m.group(1).split("#")[0].replace("`", " ").split()
                if any(w in targets for w in words):
                    bad.append(f"{f.relative_to(ROOT)}: {line.strip()}")
    assert not bad, "\n".join(bad)
