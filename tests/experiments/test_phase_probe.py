"""experiments/phase_probe.py: line amplitudes, phase coupling, the ball-pass order, the probe."""

import h5py
import numpy as np
import pytest

from tests.conftest import load_experiment

SPR = 1024


@pytest.fixture(scope="module")
def bench():
    return load_experiment("phase_probe")


def harmonics(order, amplitudes, phases, revolutions=20.0):
    m = np.arange(int(revolutions * SPR))
    return sum(a * np.cos(2 * np.pi * (k + 1) * order * m / SPR + p)
               for k, (a, p) in enumerate(zip(amplitudes, phases, strict=True)))


def test_a_line_reads_half_its_amplitude_at_its_phase(bench):
    y = 3.0 + harmonics(10.884, [2.0, 0.5], [0.7, -2.0])
    z = bench.line_amplitudes(y, [10.884, 2 * 10.884])
    np.testing.assert_allclose(z, [1.0 * np.exp(0.7j), 0.25 * np.exp(-2.0j)], atol=2e-4)


def test_phase_coupling_ignores_a_shift_of_the_angle_the_absolute_phase_does_not(bench):
    """Harmonics k of one angle: shifting it by phi0 turns harmonic k by k phi0."""
    order, amplitudes, c = 10.884, [1.0, 0.6, 0.3], np.array([0.4, -1.1, 2.5])
    k = np.arange(1, 4)
    z = np.array([bench.line_amplitudes(harmonics(order, amplitudes, c + k * phi0),
                                        order * k) for phi0 in (0.0, 1.3)])
    coupling = bench.phase_coupling(z)
    np.testing.assert_allclose(coupling[0], coupling[1], atol=5e-4)
    expected = 0.5 * np.array(amplitudes[1:]) * np.exp(1j * (c[1:] - k[1:] * c[0]))
    np.testing.assert_allclose(coupling[0], expected, atol=5e-4)
    assert np.abs(z[0, 1:] - z[1, 1:]).min() > 0.1


def test_the_ball_pass_order_is_where_the_healthy_bearing_puts_its_line(bench,
                                                                       single_fault_dataset):
    from datasets.healthy_reference import stored_config
    from sim.analysis import angular_resample

    order = bench.ball_pass_order(stored_config(single_fault_dataset).base_case())
    with h5py.File(single_fault_dataset, "r") as f:
        healthy = int(np.flatnonzero(f["labels/kinds"][:].sum(1) == 0)[0])
        ias = f["signals"][healthy].astype(float) + f["records/nominal_speed"][healthy]
        fs = float(f.attrs["fs"])
    y = angular_resample(ias, ias, fs, SPR)[1]
    grid = np.arange(10.0, 12.0, 0.002)
    peak = grid[np.abs(bench.line_amplitudes(y, grid)).argmax()]
    assert abs(peak - order) < 0.01, (peak, order)


def test_feature_sets_are_taken_against_the_healthy_records_of_the_fit_rows(bench):
    lines = np.array([[1 + 1j, 2.0], [1 - 1j, 2j], [3.0, 1.0], [1j, -1.0]])
    s = {"lines": lines, "kinds": np.array([[0] * 6, [0] * 6, [1] + [0] * 5, [0] * 6], bool),
         "operating": np.ones((4, 2)), "condition": np.zeros(4, int)}
    sets = bench.feature_sets(s, np.array([True, True, True, False]))
    level = 20 * np.log10(np.abs(lines))
    np.testing.assert_allclose(sets["level"][:, :2], level - level[:2].mean(0))
    absolute = sets["level + absolute phase"][:, 4:]
    np.testing.assert_allclose(absolute[:, [0, 2]], np.column_stack(
        [lines[:, 0].real - 1.0, lines[:, 0].imag - 0.0]))


def test_main_prints_a_row_per_race(bench, single_fault_dataset, capsys):
    assert bench.main(["--data", str(single_fault_dataset), "--n", "40", "--snr-db", "0"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("40 training-split records, 0 dB")
    assert "| distributed_inner |" in out and "| distributed_outer |" in out
    with pytest.raises(SystemExit):
        bench.main(["--data", "missing.h5"])
    assert "--data" in capsys.readouterr().err


@pytest.mark.slow  # the default suite's longest test (about 106 s): a one-off probe's
def test_stacking_finds_what_a_feature_adds_to_the_scores_and_nothing_more(bench):
    """The network's inner-race score is mostly a nuisance that a feature measures; the
    outer race's score is all there is. Trees on the logit alone rank as the score does."""
    rng = np.random.default_rng(0)
    n = 1000
    kinds = np.zeros((n, 6), bool)
    kinds[:, :2] = rng.random((n, 2)) < 0.5
    hidden = rng.normal(size=n)
    scores = np.full((n, 6), 0.5)
    scores[:, 0] = 1 / (1 + np.exp(-(2.0 * kinds[:, 0] - 1.0 + 0.5 * rng.normal(size=n)
                                     + 3.0 * hidden)))
    scores[:, 1] = 1 / (1 + np.exp(-(3.0 * kinds[:, 1] - 1.5 + rng.normal(size=n))))
    features = {"alone": np.empty((n, 0)), "with": np.column_stack(
        [hidden, rng.normal(size=n)])}
    auroc = bench.stacked_auroc(scores, features, kinds)
    assert auroc[("distributed_inner", "with")] > auroc[("distributed_inner", "network")] + 0.1
    assert abs(auroc[("distributed_inner", "alone")] - auroc[("distributed_inner", "network")]) \
        < 0.03
    assert abs(auroc[("distributed_outer", "with")] - auroc[("distributed_outer", "network")]) \
        < 0.03


def test_a_missing_checkpoint_is_refused_before_any_work(bench, single_fault_dataset, capsys):
    with pytest.raises(SystemExit):
        bench.main(["--data", str(single_fault_dataset), "--checkpoint", "none.pt"])
    assert "--checkpoint none.pt: no such file" in capsys.readouterr().err


def test_beside_fits_and_scores_only_the_records_holding_that_kind(bench, single_fault_dataset,
                                                                   capsys, monkeypatch):
    """--beside localized_inner: the probe sees the inner-spall records only, where a line
    level tells the inner-race waviness (AUROC 1), while the references still come from
    the healthy fit rows; --lines reaches amplitudes."""
    n, rng = 400, np.random.default_rng(0)
    kinds = np.zeros((n, 6), bool)
    kinds[n // 2:, 3] = True                      # a quarter healthy, half an inner spall
    kinds[n // 4:, 0] = rng.random(n - n // 4) < 0.5
    kinds[n // 4:, 1] = rng.random(n - n // 4) < 0.5
    z = 1.0 + 0.1 * rng.standard_normal((n, 9)) + 0j
    z[kinds[:, 0], 2] *= 3.0                                   # the third line: 9.5 dB up
    z[kinds[:, 1], 4] *= 3.0
    seen = {}

    def fake_amplitudes(path, records, snr_db, noise_seed=1, lines=6):
        seen["lines"] = lines
        return {"lines": z[:, :lines], "kinds": kinds,
                "operating": np.tile([600.0, 20.0], (n, 1)), "condition": np.zeros(n, int)}

    monkeypatch.setattr(bench, "amplitudes", fake_amplitudes)
    monkeypatch.setattr(bench, "training_split_records", lambda parser, args: np.arange(n))
    assert bench.main(["--data", str(single_fault_dataset), "--lines", "9",
                       "--beside", "localized_inner"]) == 0
    out = capsys.readouterr().out
    assert seen["lines"] == 9
    assert out.startswith(f"{n} training-split records, {n // 2} of them holding "
                          "localized_inner, clean, 9 lines")
    inner = next(line for line in out.splitlines() if line.startswith("| distributed_inner"))
    assert [float(v) for v in inner.strip("|").split("|")[1:]] == [1.0, 1.0, 1.0]
    assert bench.main(["--data", str(single_fault_dataset), "--without", "localized_inner"]) == 0
    out = capsys.readouterr().out
    assert f"{n} training-split records, {n // 2} of them without localized_inner" in out
    inner = next(line for line in out.splitlines() if line.startswith("| distributed_inner"))
    assert min(float(v) for v in inner.strip("|").split("|")[1:]) > 0.95   # 40 fit rows
    with pytest.raises(SystemExit):
        bench.main(["--data", str(single_fault_dataset), "--lines", "1"])
    assert "--lines 1: accepted at least 2" in capsys.readouterr().err
