"""experiments/level_probe.py: the healthy reference, the line levels, and the probe."""

import numpy as np
import pytest

from tests.conftest import load_experiment
from tests.datasets.conftest import write_synthetic_dataset


@pytest.fixture(scope="module")
def bench():
    return load_experiment("level_probe")


def test_the_reference_is_the_healthy_mean_at_each_condition(bench):
    absolute = np.array([[1.0, 2.0], [3.0, 4.0], [10.0, 10.0], [20.0, 30.0], [0.0, 0.0]])
    condition = np.array([0, 0, 1, 1, 0])
    healthy = np.array([True, True, True, False, False])
    reference = bench.healthy_reference(absolute, condition, healthy)
    np.testing.assert_allclose(reference, [[2, 3], [2, 3], [10, 10], [10, 10], [2, 3]])
    with pytest.raises(ValueError, match="operating condition 1: no healthy record"):
        bench.healthy_reference(absolute, condition, np.array([1, 0, 0, 0, 0], bool))


def test_line_levels_take_the_peak_near_each_harmonic(bench):
    spectrum = np.zeros((1, 512))
    for k in range(1, 6):                        # order 10.9 k at 8 bins an order
        spectrum[0, int(round(k * 10.9 * 8)) + 2] = float(k)
    spectrum[0, 100] = 99.0                      # far from every harmonic
    np.testing.assert_allclose(bench.line_levels(spectrum), [[1, 2, 3, 4, 5]])


@pytest.mark.slow  # ~25 s: simulates the probe's records
def test_a_line_rescaled_by_the_fault_is_found_against_the_reference_only(bench):
    """A kind that raises a line by 2 dB, where the healthy line stands 2 dB higher at each
    next condition (so a faulty record's level is the next condition's healthy one): the
    residual finds it, the level alone does not."""
    rng = np.random.default_rng(0)
    n = 1200
    condition = rng.integers(0, 8, n)
    kinds = np.zeros((n, 6), bool)
    kinds[:, 0] = rng.random(n) < 0.5
    kinds[:, 1] = rng.random(n) < 0.5
    absolute = rng.normal(0.0, 0.3, (n, 512))
    line = int(round(10.9 * 8))                  # the healthy line: its level set by the load
    absolute[:, line] += 2.0 * condition + 2.0 * kinds[:, 0]
    s = {"absolute": absolute, "relative": absolute - absolute.mean(1, keepdims=True),
         "scalars": np.zeros((n, 3)), "kinds": kinds, "condition": condition}
    fit = np.arange(n) < int(0.7 * n)
    scores = load_experiment("resolution_probe").probe({**bench.feature_sets(s, fit),
                                                       "kinds": kinds})
    assert scores[("distributed_inner", "residual")] > 0.95
    assert scores[("distributed_inner", "line residual")] > 0.95
    assert scores[("distributed_inner", "lines")] < 0.75  # no speed or load to go by here
    assert scores[("distributed_inner", "relative")] < 0.75
    assert scores[("distributed_outer", "residual")] < 0.65  # nothing marks it


@pytest.mark.slow  # ~20 s: the probe's whole command
def test_main_reads_the_training_split(bench, tmp_path, capsys):
    path = write_synthetic_dataset(tmp_path / "s.h5", [0, 1, 2, 3] * 10, 900.0, 60.0,
                                   n_samples=8192)
    assert bench.main(["--data", str(path), "--n", "24"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("24 training-split records, clean")
    assert "| distributed_inner |" in out and "line residual" in out
    with pytest.raises(SystemExit):
        bench.main(["--data", str(tmp_path / "missing.h5")])
    assert "--data" in capsys.readouterr().err
