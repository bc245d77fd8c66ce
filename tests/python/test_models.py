"""The registries are the one list of what a config can name: `dem models`
(printed from them) must agree with the workflow schema's choices and with
the config reference in docs/config.md."""
import json
import subprocess

import pytest
import yaml

from engine_samples import DEM, ROOT

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")


@pytest.fixture(scope="module")
def models():
    out = subprocess.run([str(DEM), "models", "--json"], capture_output=True, text=True, check=True).stdout
    return {kind: [e["name"] for e in entries] for kind, entries in json.loads(out).items()}


def schema():
    return yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())


def test_the_schema_offers_exactly_the_registered_laws(models):
    contact = schema()["properties"]["engine"]["properties"]["contact"]["properties"]
    for kind in ("normal", "damping", "tangential"):
        assert contact[kind]["enum"] == models[f"contact.{kind}"], kind
    studies = schema()["properties"]["studies"]["properties"]
    assert studies["tangential"]["properties"]["laws"]["items"]["enum"] == models["contact.tangential"]


def test_the_config_reference_names_every_registered_law(models):
    text = (ROOT / "docs" / "config.md").read_text()
    for kind, names in models.items():
        assert f"`{kind}`" in text, kind
        for name in names:
            assert f'"{name}"' in text, (kind, name)


def test_every_law_has_a_description(models):
    out = json.loads(subprocess.run([str(DEM), "models", "--json"], capture_output=True, text=True,
                                    check=True).stdout)
    for kind, entries in out.items():
        for e in entries:
            assert len(e["description"]) > 20, (kind, e)
