"""benchmarks/detectability.py: how detectable each fault is, against the Neyman-Pearson bound."""

import json
from dataclasses import replace

import h5py
import numpy as np
import pytest
from scipy.stats import norm

import sim
from tests.conftest import load_benchmark

det = load_benchmark("detectability")


def test_the_neyman_pearson_recall_is_the_matched_filters_by_monte_carlo():
    """A known signal in white Gaussian noise: the matched filter s.y, thresholded at the
    (1 - alpha) quantile of its noise-only values, detects with probability
    Q(Q^-1(alpha) - ||s|| / sigma)."""
    rng = np.random.default_rng(0)
    s = rng.standard_normal(64)
    sigma = np.linalg.norm(s) / 2.0  # d = 2
    trials = 40_000
    h0 = (sigma * rng.standard_normal((trials, s.size))) @ s
    h1 = (s + sigma * rng.standard_normal((trials, s.size))) @ s
    for alpha in (0.01, 0.05, 0.2):
        threshold = np.quantile(h0, 1 - alpha)
        measured = np.mean(h1 > threshold)
        expected = det.neyman_pearson_recall(2.0, alpha)
        assert measured == pytest.approx(expected, abs=4 * np.sqrt(expected / trials) + 0.005)
    assert det.neyman_pearson_recall(0.0, 0.05) == pytest.approx(0.05)
    with pytest.raises(ValueError, match="alpha"):
        det.neyman_pearson_recall(1.0, 0.0)


def test_the_fewest_errors_fall_with_the_index_from_all_misses_to_none():
    """d = 0: a detector is a coin of bias alpha, so with fewer faults than negatives the
    best is never to say present (all 10 missed); d = 20: almost no error."""
    none, alpha = det.fewest_errors(np.zeros(10), 100)
    assert none == pytest.approx(10.0, abs=1e-3) and alpha < 1e-4
    errors = [det.fewest_errors(np.full(10, d), 100)[0] for d in (1.0, 2.0, 4.0, 20.0)]
    assert np.all(np.diff(errors) < 0)
    assert errors[-1] < 1e-3


def test_the_masked_index_without_a_rest_is_the_signatures_energy_over_sigma2():
    """Parseval: with nothing else in the record, the bin-by-bin sum is sum(s^2) / sigma^2
    (exact for lines at bin centres under the Hann window, away from the ends)."""
    n = 4096
    t = np.arange(n)
    s = 0.3 * np.sin(2 * np.pi * 100 * t / n) + 0.1 * np.cos(2 * np.pi * 437 * t / n)
    sigma2 = 0.01
    assert det.masked_energy(s, np.zeros(n), sigma2) == pytest.approx(
        np.sum(s * s) / sigma2, rel=0.01)


def test_a_line_under_a_stronger_line_of_the_rest_counts_for_little():
    n = 4096
    t = np.arange(n)
    line = 0.01 * np.sin(2 * np.pi * 200.3 * t / n)
    free = det.masked_energy(line, np.zeros(n), 1e-6)
    far = det.masked_energy(line, np.sin(2 * np.pi * 900.3 * t / n), 1e-6)
    under = det.masked_energy(line, np.sin(2 * np.pi * 200.3 * t / n), 1e-6)
    assert far == pytest.approx(free, rel=0.02)
    # the rest's line, 100 times stronger, takes that bin: (1 / 100)^2 of its power is left
    assert under < 2e-3 * free


@pytest.fixture(scope="module")
def two_faults():
    case = sim.Case(signal=sim.Signal(fs=2560.0, duration=0.4, settle_time=0.1),
                    faults=(sim.Fault("distributed_outer", order=8, amplitude=2e-6),
                            sim.Fault("localized_inner", width=1e-3, depth=20e-6)))
    return case, sim.simulate(case).carrier_ias


def test_a_fault_alone_in_its_record_has_one_index_twin_and_alone(two_faults):
    case, _ = two_faults
    one = case.with_faults(case.faults[0])
    x = sim.simulate(one).carrier_ias
    (row,) = det.fault_indices(one, x, 0.0)
    assert row["d_twin"] == pytest.approx(row["d_alone"], rel=1e-9)
    assert row["d_masked"] < row["d_alone"]  # the healthy lines mask some of it
    # with no other fault, nothing masks it for a detector that knows the healthy lines:
    # the Hann-weighted energy of a stationary signature, its plain energy to a few per cent
    assert row["d_other"] == pytest.approx(row["d_alone"], rel=0.05)
    # d is the signature's norm over sigma: 20 dB more SNR, 10 times the index
    (louder,) = det.fault_indices(one, x, 20.0)
    assert louder["d_alone"] == pytest.approx(10 * row["d_alone"], rel=1e-9)


def test_indices_in_a_compound_do_not_depend_on_the_offset_it_was_stored_about(two_faults):
    case, x = two_faults
    absolute = det.fault_indices(case, x, 0.0)
    stored = det.fault_indices(case, (x - x.mean()).astype(np.float32), 0.0)
    assert [r["kind"] for r in absolute] == ["distributed_outer", "localized_inner"]
    for a, b in zip(absolute, stored, strict=True):
        for key in det.INDICES:
            assert b[key] == pytest.approx(a[key], rel=1e-4)
    # the spall raises the record's power, so the noise, far more than the waviness does
    assert absolute[1]["d_alone"] > absolute[0]["d_alone"]
    # the spall's lines mask the waviness even where the healthy lines are known
    waviness = absolute[0]
    assert waviness["d_masked"] <= waviness["d_other"] < waviness["d_alone"]
    only = det.fault_indices(case, x, 0.0, kinds={"localized_inner"})
    assert [r["kind"] for r in only] == ["localized_inner"]
    assert only[0]["d_twin"] == pytest.approx(absolute[1]["d_twin"])


def test_a_record_simulated_afresh_has_the_stored_records_indices(two_faults):
    case, x = two_faults
    fresh = det.fault_indices(case, None, 0.0)
    for a, b in zip(det.fault_indices(case, x, 0.0), fresh, strict=True):
        for key in det.INDICES:
            assert b[key] == pytest.approx(a[key], rel=1e-9)


def test_twice_the_record_gives_a_stationary_fault_sqrt2_times_the_index(two_faults):
    """The signature's energy grows with the record's length, the noise per sample does
    not (the SNR is set on the record's power, which stays): d grows as sqrt(length)."""
    case, _ = two_faults
    one = case.with_faults(case.faults[0])
    longer = replace(one, signal=replace(one.signal, duration=2 * one.signal.duration))
    (short,) = det.fault_indices(one, None, 0.0)
    (long,) = det.fault_indices(longer, None, 0.0)
    assert long["d_alone"] / short["d_alone"] == pytest.approx(np.sqrt(2), rel=0.05)


def _predictions(tmp_path, dataset, records):
    with h5py.File(dataset) as f:
        truth = f["labels/kinds"][:].astype(bool)[records]
    missed = truth.copy()
    missed[:, 0] = False  # never finds distributed_inner
    path = tmp_path / "test_predictions.npz"
    np.savez(path, record=np.asarray(records), kinds=missed, kinds_true=truth,
             scores=missed.astype(float))
    return path, truth


def test_end_to_end_on_a_dataset_file(tmp_path, single_fault_dataset):
    records = np.arange(12)
    path, truth = _predictions(tmp_path, single_fault_dataset, records)
    out = tmp_path / "out"
    assert det.main(["--predictions", str(path), "--data", str(single_fault_dataset),
                     "--snr-db", "0", "--limit", "6", "--out", str(out),
                     "--no-progress"]) == 0
    result = json.loads((out / "detectability.json").read_text())
    chosen = records[truth.any(axis=1)][:6]
    assert [r["record"] for r in result["faults"]] == [int(r) for r in chosen]
    span = chosen[-1] + 1  # the records read: the fewest errors count their negatives
    for kind, s in result["summary"].items():
        assert s["recall"] == (0.0 if kind == "distributed_inner" else 1.0)
        assert s["negatives"] == int((~truth[:span, sim.FAULT_KINDS.index(kind)]).sum())
        assert s["d_for_0.95"] == pytest.approx(norm.isf(s["false_alarm_rate"]) + 1.6449,
                                                rel=1e-4)
    assert (out / "detectability.png").stat().st_size > 0
    assert "| kind |" in (out / "detectability.md").read_text()
    assert result["duration"] is None


def test_with_a_duration_the_records_are_simulated_afresh_at_that_length(
        tmp_path, single_fault_dataset):
    path, _ = _predictions(tmp_path, single_fault_dataset, np.arange(12))
    runs = {}
    for name, extra in (("stored", []), ("longer", ["--duration", "4.0"])):
        out = tmp_path / name
        assert det.main(["--predictions", str(path), "--data", str(single_fault_dataset),
                         "--snr-db", "0", "--limit", "2", "--kinds", "localized_outer",
                         "localized_inner", "distributed_ball", "--out", str(out),
                         "--no-progress", *extra]) == 0
        runs[name] = json.loads((out / "detectability.json").read_text())
    assert runs["longer"]["duration"] == 4.0
    assert "simulated at 4 s" in (tmp_path / "longer" / "detectability.md").read_text()
    stored, longer = runs["stored"]["faults"], runs["longer"]["faults"]
    assert [r["record"] for r in longer] == [r["record"] for r in stored]
    # twice the stored two seconds: each index grows, by about sqrt(2)
    for a, b in zip(stored, longer, strict=True):
        assert 1.2 < b["d_alone"] / a["d_alone"] < 1.6


@pytest.mark.parametrize("extra, message", [
    (["--kinds", "cracked_gear"], "--kinds"),
    (["--limit", "0"], "--limit"),
    (["--data", "missing.h5"], "--data"),
    (["--duration", "0"], "--duration"),
])
def test_bad_input_is_refused_before_any_simulation(tmp_path, single_fault_dataset, capsys,
                                                    extra, message):
    path, _ = _predictions(tmp_path, single_fault_dataset, np.arange(4))
    args = ["--predictions", str(path), "--data", str(single_fault_dataset), "--snr-db", "0",
            "--out", str(tmp_path / "out"), *extra]
    with pytest.raises(SystemExit):
        det.main(args)
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_predictions_on_another_file_are_refused(tmp_path, single_fault_dataset, capsys):
    path, truth = _predictions(tmp_path, single_fault_dataset, np.arange(4))
    data = dict(np.load(path))
    data["kinds_true"] = ~truth
    np.savez(path, **data)
    with pytest.raises(SystemExit):
        det.main(["--predictions", str(path), "--data", str(single_fault_dataset),
                  "--snr-db", "0", "--out", str(tmp_path / "out")])
    assert "differ from" in capsys.readouterr().err


def test_the_snr_is_needed_when_the_run_does_not_say(tmp_path, single_fault_dataset, capsys):
    path, _ = _predictions(tmp_path, single_fault_dataset, np.arange(4))
    with pytest.raises(SystemExit):
        det.main(["--predictions", str(path), "--data", str(single_fault_dataset)])
    assert "--snr-db" in capsys.readouterr().err
