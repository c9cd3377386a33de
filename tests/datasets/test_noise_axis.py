"""The schema-2.1 benchmark's noise axis: white noise at an SNR set on the healthy
reference's power above a cut, the gearbox's own vibration (docs/benchmark/DEFINITION_2_1.md).

References: Parseval (a sinusoid of amplitude a has power a^2 / 2; white noise of unit
variance has 1 - 2 f_c / fs of its power above f_c), the sampling error of a variance
(relative standard deviation sqrt(2 / n)).
"""

import math

import h5py
import numpy as np
import pytest

from datasets.features import vibration_power
from datasets.noise_floor import noise_cut_hz
from datasets.torch_dataset import IASDataset
from tests.test_train import schema2_dataset  # noqa: F401 - a fixture

FS = 5120.0


def test_the_power_above_the_cut_is_the_lines_above_it_and_none_of_the_wander():
    t = np.arange(16384) / FS
    wander = 13.0 + 0.5 * np.sin(2 * math.pi * 1.3 * t) + 0.2 * np.sin(2 * math.pi * 4.1 * t)
    vibration = 1e-3 * np.sin(2 * math.pi * 191.0 * t) + 4e-4 * np.sin(2 * math.pi * 382.0 * t)
    expected = (1e-3 ** 2 + 4e-4 ** 2) / 2
    # the wander stands 50 dB over the vibration: a rectangular window's leakage, or a
    # high-pass filter's start at the edges, would show it
    assert vibration_power(wander + vibration, FS, 20.0) == pytest.approx(expected, rel=0.01)
    noise = np.random.default_rng(0).standard_normal(16384)
    assert vibration_power(noise, FS, 20.0) == pytest.approx(1 - 2 * 20.0 / FS,
                                                             rel=4 * math.sqrt(2 / 16384))
    with pytest.raises(ValueError, match="cut_hz = 3000.0: accepted 0 < Hz < fs / 2"):
        vibration_power(noise, FS, 3000.0)


def test_the_cut_is_times_the_speed_loop_s_bandwidth_and_refused_inside_it(
        schema2_dataset):  # noqa: F811
    assert noise_cut_hz(schema2_dataset) == 4 * 5.0  # the default gearbox's 5 Hz loop
    assert noise_cut_hz(schema2_dataset, 2.5) == 12.5
    for bad in (0.5, float("nan"), True):
        with pytest.raises(ValueError, match="noise_cut_factor = .*accepted a number >= 1"):
            noise_cut_hz(schema2_dataset, bad)


def test_at_0_db_the_added_noise_has_the_reference_s_power_above_the_cut(
        schema2_dataset):  # noqa: F811
    """The dataset's noise at 0 dB, record by record: its power is the record's true
    healthy reference's above the cut (within the sampling error of a variance), and the
    reference gets noise of the same power from a stream of its own."""
    with h5py.File(schema2_dataset, "r") as f:
        n = f["signals"].shape[0]
    records = np.arange(n)
    cut = noise_cut_hz(schema2_dataset)
    clean = IASDataset(schema2_dataset, records, length=None, normalize="none",
                       return_dict=False)
    noisy = IASDataset(schema2_dataset, records, length=None, normalize="none", snr_db=0.0,
                       snr_on="vibration", noise_cut_hz=cut, return_dict=False)
    for r in records:
        reference = noisy.read_reference(int(r))
        _, x, _ = clean._measured(int(r))
        _, y, _ = noisy._measured(int(r))
        added = np.var(y - x)
        assert added == pytest.approx(vibration_power(reference, noisy.fs, cut),
                                      rel=5 * math.sqrt(2 / x.size))
    with pytest.raises(ValueError, match="noise_cut_hz = 20.0 with snr_on = 'reference'"):
        IASDataset(schema2_dataset, records, snr_db=0.0, snr_on="reference", noise_cut_hz=cut)


def test_the_commands_take_the_axis_and_refuse_a_cut_inside_the_speed_loop(
        schema2_dataset, tmp_path, capsys):  # noqa: F811
    import train
    from tests.conftest import load_benchmark
    from tests.test_train import compose_train

    data = train.build_data(compose_train(schema2_dataset, "data.noise_on=vibration",
                                          "data.snr_db=0", "data.split.by=unit"))
    assert data["train"].snr_on == "vibration" and data["train"].noise_cut_hz == 20.0
    with pytest.raises(train.ConfigError, match=r"data.noise_cut_factor = 0.5: accepted"):
        train.build_data(compose_train(schema2_dataset, "data.noise_on=vibration",
                                       "data.noise_cut_factor=0.5", "data.split.by=unit"))
    bench = load_benchmark("diagnosis")
    for extra, words in ((["--noise-on", "vibration", "--noise-cut-factor", "0.5"],
                          "--noise-cut-factor = 0.5: accepted a number >= 1"),
                         (["--noise-on", "reference", "--noise-cut-factor", "4"],
                          "--noise-cut-factor: accepted with --noise-on vibration only")):
        assert bench.main(["--data", str(schema2_dataset), "--out", str(tmp_path / "o"),
                           *extra]) == 2
        assert words in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
