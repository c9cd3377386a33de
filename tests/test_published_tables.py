"""The published benchmark tables are their JSON's: every committed ``results.md``
regenerates from its ``results.json`` byte for byte, and the README's table of record
holds the figures of ``docs/benchmark/schema2/seeds/results.json``."""

import json
import math
from pathlib import Path

import pytest

from tests.conftest import load_benchmark

ROOT = Path(__file__).resolve().parents[1]
PUBLISHED = sorted((ROOT / "docs" / "benchmark").rglob("results.json"))
README_LABELS = {"cnn": "| 1D-CNN", "trees": "| gradient-boosted trees",
                 "envelope": "| envelope analysis", "coherence": "| coherence (the seed"}


def test_there_are_published_tables():
    assert ROOT / "docs/benchmark/schema2/seeds/results.json" in PUBLISHED


@pytest.mark.parametrize("path", PUBLISHED, ids=[str(p.parent.relative_to(ROOT))
                                                 for p in PUBLISHED])
def test_each_table_regenerates_from_its_json_byte_for_byte(path):
    rows = json.loads(path.read_text())
    maker = load_benchmark("seed_spread" if "seeds" in rows[0] else "diagnosis")
    assert maker.table(rows) + "\n" == path.with_name("results.md").read_text()


def test_the_readme_table_is_the_seeds_json():
    spread = load_benchmark("seed_spread")
    rows = json.loads((ROOT / "docs/benchmark/schema2/seeds/results.json").read_text())
    readme = (ROOT / "README.md").read_text().splitlines()
    for method, label in README_LABELS.items():
        line = next(x for x in readme if x.startswith(label))
        cells = [c.strip().strip("*") for c in line.split("|")[2:-1]]
        unit = sorted((r for r in rows if r["split"] == "unit" and r["method"] == method),
                      key=lambda r: -r["snr_db"])  # clean, 10, 0, -5 dB
        assert cells[:4] == [spread.cell(r["exact_match"]) for r in unit], method
        assert cells[4] == spread.cell(unit[0]["contribution_mae"]), method
        operating = {r["snr_db"]: r for r in rows
                     if r["split"] == "operating" and r["method"] == method}
        shown = [c.strip().strip("*") for c in cells[5].split("/")]
        assert shown == [spread.cell(operating[s]["exact_match"]) for s in (math.inf, 0.0)]
