"""The probes behind issue 37's, 38's and 42's numbers still run on today's code."""

import math

import numpy as np
import pytest

from tests.conftest import load_experiment


def test_the_encoder_s_equivalent_snr_is_its_noise_against_the_vibration_above_the_cut():
    probe = load_experiment("encoder_noise_level")
    fs = 5120.0
    t = np.arange(8192) / fs
    reference = 13.0 + 0.4 * np.sin(2 * math.pi * 2.0 * t) + 1e-3 * np.sin(2 * math.pi * 191 * t)
    true = 13.0 + 0.3 * np.sin(2 * math.pi * 1.5 * t)
    noise = 1e-4 * np.sin(2 * math.pi * 300.0 * t)  # 20 dB under the reference's line
    assert probe.equivalent_snr_db(true, true + noise, reference, fs, 20.0) == pytest.approx(
        20.0, abs=0.05)


def test_the_encoder_noise_probe_prints_its_table(capsys):
    assert load_experiment("encoder_noise_level").main(["--duration", "0.2"]) == 0
    out = capsys.readouterr().out
    assert "| typical (2048 lines, 50 MHz, 5 ns) |" in out and out.count("\n|") >= 12


@pytest.mark.slow  # ~20 s: compiles and times both kernels
def test_the_effects_kernel_probe_times_three_sides(capsys):
    assert load_experiment("effects_kernel_entry").main(["--repeats", "1"]) == 0
    out = capsys.readouterr().out
    assert "effects kernel, every switch off" in out and "x1.000" in out


@pytest.mark.slow  # ~30 s: simulates a record on every side
def test_the_schema_cost_probe_prints_both_ratios(capsys):
    assert load_experiment("schema_cost").main(["--records", "1", "--repeats", "1",
                                                "--duration", "0.2"]) == 0
    out = capsys.readouterr().out
    assert "schema 2.1 / schema 2.0:" in out and "schema 2.1 / schema 1, equal labels" in out


@pytest.mark.slow  # ~30 s: 16 conditions, contact loss on and off
def test_the_mesh_slack_probe_measures_every_condition(tmp_path, capsys):
    import json

    out = tmp_path / "slack.json"
    assert load_experiment("mesh_slack").main(["--units", "1", "--duration", "0.1",
                                               "--out", str(out)]) == 0
    assert out.is_file() and json.loads(out.read_text())
    assert "20" in capsys.readouterr().out


@pytest.mark.slow  # ~2 min: compiles the IMEX kernel four times over, each with a part out
def test_the_imex_step_cost_probe_finds_every_part_and_prints_the_bound(capsys):
    assert load_experiment("imex_step_cost").main(["--records", "1", "--steps", "10",
                                                   "--repeats", "1"]) == 0
    out = capsys.readouterr().out
    for part in ("no_newton_rhs", "no_solve", "no_stiffness", "no_newton", "rk4"):
        assert f"| {part} |" in out
    assert "with no own work 3.33 x" in out and "at most 2.81 x" in out


def test_the_integrators_probe_compares_the_records_two_work_directories_share(tmp_path,
                                                                             capsys):
    """Two directories of records, one a copy of the other with a line 1 dB (+12 %) up on
    one record: the probe finds that record and its line, and nothing on the others."""
    import json

    probe = load_experiment("integrators_on_records")
    fs = probe.FS
    t = np.arange(16384) / fs
    rng = np.random.default_rng(0)
    for k, load in enumerate((100.0, 100.0, 500.0)):
        signal = (13.0 + 1e-3 * np.sin(2 * math.pi * 255.0 * t)
                  + 1e-4 * np.sin(2 * math.pi * 640.0 * t) + 1e-6 * rng.standard_normal(t.size))
        record = {"signal": signal, "reference": signal,
                  "label_contributions": np.zeros(6, np.float32),
                  "meta": json.dumps({"operating": [800.0, load]})}
        for side, gain in (("a", 1.0), ("b", 10 ** (1 / 20) if k == 1 else 1.0)):
            (tmp_path / side).mkdir(exist_ok=True)
            changed = dict(record, signal=signal + (gain - 1) * 1e-4
                           * np.sin(2 * math.pi * 640.0 * t))
            np.savez(tmp_path / side / f"{k:08d}.npz", **changed)
    assert probe.main([str(tmp_path / "a"), str(tmp_path / "b")]) == 0
    out = capsys.readouterr().out
    assert "3 records in both" in out
    line = next(row for row in out.splitlines() if row.startswith("| lines [dB]"))
    assert line.split("|")[4].strip() == "00000001"
    assert float(line.split("|")[3]) == pytest.approx(1.0, abs=0.05)
    assert "| 100 | 2 | 1 |" in out and "| 500 | 1 | 0 |" in out
