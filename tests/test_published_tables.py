"""The published benchmark tables are their JSON's: every committed ``results.md``
regenerates from its ``results.json`` byte for byte, each row names where it came from
(the commit, the sha256 of the checkpoints and splits it used: they match the published
files), and the tables of record in ``README.md`` and ``docs/benchmark/README.md`` hold
the figures of ``docs/benchmark/schema2/seeds/results.json``."""

import hashlib
import json
import math
import re
import subprocess
from pathlib import Path

import pytest

from benchmarks.support.adapted import is_cnn_row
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
    joined = "seeds" in rows[0] or "runs" in rows[0]  # seed_spread.py, over seeds or folds
    maker = load_benchmark("seed_spread" if joined else "diagnosis")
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


def _blocks(provenance):
    """A row's provenance and, for a row joined over seeds (or folds), each run's row's."""
    yield provenance
    for inner in provenance.get("seeds", provenance.get("runs", ())):
        yield from _blocks(inner)


def _rows():
    return [(path, row) for path in PUBLISHED for row in json.loads(path.read_text())]


def test_every_row_names_its_commit_and_what_it_scored():
    for path, row in _rows():
        where = f"{path.relative_to(ROOT)}: {row['split']} {row['method']} {row['snr_db']}"
        assert "provenance" in row, where
        for over in ("seeds", "runs"):  # benchmarks/seed_spread.py: each run's row's
            if over in row:
                assert len(row["provenance"][over]) == row[over], where
        for block in _blocks(row["provenance"]):
            assert re.fullmatch("[0-9a-f]{40}", block["commit"] or ""), where
            if not {"seeds", "runs"} & set(block):  # diagnosis.py (and merge_results.py)
                assert isinstance(block["checkpoints"], dict), where
                assert isinstance(block["splits"], dict), where
                assert is_cnn_row(row["method"]) or not block["checkpoints"], where


def test_the_hashes_are_those_of_the_published_files():
    """A checkpoint or splits file named under docs/ and present must hash as recorded
    (one elsewhere, such as outputs/, is a local run's, not checked)."""
    checked = set()
    for path, row in _rows():
        for block in _blocks(row["provenance"]):
            for name, digest in {**block.get("checkpoints", {}),
                                 **block.get("splits", {})}.items():
                file = ROOT / name
                if digest is None or not name.startswith("docs/") or not file.is_file():
                    continue
                assert hashlib.sha256(file.read_bytes()).hexdigest() == digest, (
                    f"{path.relative_to(ROOT)} names {name} with another sha256")
                checked.add(name)
    # not vacuous: the benchmark of record names its published CNN and its splits
    assert {"docs/benchmark/schema2/cnn_unit_seed0/checkpoints/best.pt",
            "docs/benchmark/schema2/cnn_unit_seed0/splits.json",
            "docs/benchmark/schema2/cnn_operating/splits.json"} <= checked


def _git(*argv) -> subprocess.CompletedProcess:
    return subprocess.run(["git", "-C", str(ROOT), *argv], capture_output=True, text=True)


def test_each_commit_is_in_the_repositorys_history():
    try:
        inside = _git("rev-parse", "--is-inside-work-tree").stdout.strip() == "true"
    except OSError:  # no git at all
        inside = False
    if not inside or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout: the commits cannot be looked up")
    if _git("rev-parse", "--is-shallow-repository").stdout.strip() == "true":
        pytest.skip("a shallow clone: older commits are not in it")
    commits = {block["commit"] for _, row in _rows() for block in _blocks(row["provenance"])}
    for commit in sorted(commits):
        assert _git("cat-file", "-e", f"{commit}^{{commit}}").returncode == 0, commit
        assert _git("merge-base", "--is-ancestor", commit, "HEAD").returncode == 0, commit


def _table_lines(text: str, heading: str) -> list[str]:
    """The lines of the first table after ``heading``."""
    lines = text[text.index(heading):].splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("|"))
    end = next(i for i in range(start, len(lines)) if not lines[i].startswith("|"))
    return lines[start:end]


def test_the_benchmark_index_tables_are_the_seeds_json():
    """docs/benchmark/README.md's tables of record, split by unit and by operating
    condition: exact match clean to -5 dB, mean AUROC clean / 0 dB, contribution MAE
    clean (compounds), and the range of ms per record, from the seeds' JSON."""
    spread = load_benchmark("seed_spread")
    rows = json.loads((ROOT / "docs/benchmark/schema2/seeds/results.json").read_text())
    text = (ROOT / "docs/benchmark/README.md").read_text()
    labels = {"cnn": "| CNN (`experiment=benchmark_schema2", "trees": "| gradient-boosted",
              "envelope": "| envelope", "coherence": "| coherence, orders 6-12"}
    for split, heading in (("unit", "**Split by unit.**"),
                           ("operating", "**Split by operating condition.**")):
        table = _table_lines(text, heading)
        for method, label in labels.items():
            line, = (x for x in table if x.startswith(label))
            cells = [c.strip().replace("*", "") for c in line.split("|")[2:-1]]
            mine = {r["snr_db"]: r for r in rows if r["split"] == split
                    and r["method"] == method}
            clean = mine[math.inf]
            where = (split, method)
            assert cells[:4] == [spread.cell(mine[s]["exact_match"])
                                 for s in (math.inf, 10.0, 0.0, -5.0)], where
            assert cells[4] == (f"{clean['mean_auroc']['mean']:.3f} / "
                                f"{mine[0.0]['mean_auroc']['mean']:.3f}"), where
            assert cells[5] == (f"{spread.cell(clean['contribution_mae'])} "
                                f"({clean['contribution_mae_compound']['mean']:.3f})"), where
            ms = [v * 1e3 for r in mine.values() for v in r["seconds_per_record"]["values"]]
            assert cells[6] == f"{min(ms):.0f}-{max(ms):.0f}", where
