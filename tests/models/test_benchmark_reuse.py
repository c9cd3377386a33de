"""benchmarks/diagnosis.py does no work twice: the records the encoder measures are read
back from their cache by the next run, and the CNN reads its validation records once at
each SNR, for both its thresholds and its temperature."""

import argparse
import json
import shutil

import numpy as np
import pytest

import train
from datasets.measurement import FileEncoder, cache_folder
from datasets.store import load_arrays
from models import calibration_report
from models.base import Records
from models.metrics import evaluate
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


@pytest.fixture(scope="module")
def checkpoint(schema2_dataset, tmp_path_factory):  # noqa: F811
    run = tmp_path_factory.mktemp("run")
    train.train(compose_train(schema2_dataset, "data.split.by=unit", "model=wdcnn_small",
                              "data.length=512", "trainer.max_epochs=1",
                              "trainer.patience=null"), run)
    return run / "checkpoints/best.pt"


def test_matched_tuning_reads_the_validation_records_once_per_snr(
        schema2_dataset, checkpoint, tmp_path, monkeypatch, torch_one_thread):  # noqa: F811
    bench = load_benchmark("diagnosis")
    read = []  # the records the CNN's network read, call by call
    import benchmarks.support.methods as support

    loaded = support.loaded_cnn

    def spied(ckpt, args):
        cnn = loaded(ckpt, args)
        outputs = cnn.record_outputs

        def record_outputs(records):
            read.append(records.signals.copy())
            return outputs(records)
        cnn.record_outputs = record_outputs
        return cnn
    monkeypatch.setattr(support, "loaded_cnn", spied)  # where methods() looks it up
    out = tmp_path / "bench"
    assert bench.main(["--data", str(schema2_dataset), "--out", str(out), "--split-by", "unit",
                       "--cnn-checkpoint", str(checkpoint), "--cnn-hop", "256",
                       "--methods", "cnn", "--snr", *map(str, SNRS), "--cnn-tune-snr",
                       "matched", "--threshold", "accuracy", "--no-operating-split"]) == 0
    rows = json.loads((out / "results.json").read_text())

    # What the two passes gave (thresholds tuned on one reading of the validation records,
    # the temperature fitted on another), from the pieces.
    split = bench.checkpoint_splits(checkpoint, schema2_dataset, "unit")
    val, test = split["val"], split["test"]
    data = load_arrays(schema2_dataset, references=True)
    cnn = loaded(checkpoint, argparse.Namespace(cnn_hop=256, cnn_whole=False))  # unspied
    assert len(val) and len(test)
    for snr, row in zip(SNRS, rows, strict=True):
        val_records = bench.noisy(Records.from_arrays(data, val), snr, 2, val)
        cnn.tune_thresholds(val_records, {"kinds": data["kinds"][val]}, "accuracy")
        diagnosis = cnn.predict(bench.noisy(Records.from_arrays(data, test), snr, 1, test))
        report = calibration_report(cnn.predict(val_records).scores, data["kinds"][val],
                                    diagnosis.scores, data["kinds"][test])
        assert row["snr_db"] == snr and row["thresholds_tuned_snr_db"] == snr
        assert row["thresholds"] == [float(t) for t in cnn.thresholds_]
        assert row["calibration"] == json.loads(json.dumps(report, default=str))
        expected = evaluate(diagnosis, data["kinds"][test], data["contributions"][test],
                            interaction=data["interaction"][test])
        assert row["exact_match"] == expected["exact_match"]
        assert row["macro_f1"] == expected["macro_f1"]

    # One reading of the validation records and one of the test records at each SNR.
    assert [len(x) for x in read] == [len(val), len(test)] * len(SNRS)
    val_reads = read[::2]
    assert all(not np.array_equal(a, b) for i, a in enumerate(val_reads)
               for b in val_reads[i + 1:])
