"""benchmarks/diagnosis.py does no work twice: the records the encoder measures are read
back from their cache by the next run."""

import json
import shutil

from datasets.measurement import FileEncoder, cache_folder
from tests.conftest import load_benchmark
from tests.test_train import compose_train, schema2_dataset  # noqa: F401 - a fixture

SNRS = [float("inf"), 10.0, 0.0]


def scores(rows):
    """The rows without their wall times."""
    return [{k: v for k, v in r.items() if k != "seconds_per_record"} for r in rows]


def test_a_second_measured_run_reads_the_cache_and_scores_the_same(
        schema2_dataset, tmp_path, monkeypatch):  # noqa: F811
    path = tmp_path / "s2.h5"
    shutil.copy(schema2_dataset, path)
    bench = load_benchmark("diagnosis")
    calls = []
    measure = FileEncoder.measure

    def counted(self, *args, **kwargs):
        calls.append(1)
        return measure(self, *args, **kwargs)
    monkeypatch.setattr(FileEncoder, "measure", counted)

    def run(out):
        calls.clear()
        assert bench.main(["--data", str(path), "--out", str(tmp_path / out), "--split-by",
                           "unit", "--methods", "trees", "--noise-on", "reference",
                           "--snr", "inf", "0", "--measured", "--nperseg", "256",
                           "--no-operating-split"]) == 0
        return json.loads((tmp_path / out / "results.json").read_text()), len(calls)

    first, measured = run("first")
    assert measured == 2 * 12  # every record and its reference
    assert len(list(cache_folder(path).glob("*.npz"))) == 1
    second, measured = run("second")
    assert measured == 0 and scores(second) == scores(first)
