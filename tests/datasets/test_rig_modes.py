"""A rig's housing modes from its healthy recording (datasets.rig_modes), against modes
put there by construction."""

import numpy as np
import pytest
import scipy.signal

from datasets.rig_modes import healthy_housing_modes


def _resonator(f0: float, zeta: float, fs: float):
    """A second-order band-pass of natural frequency f0 [Hz] and damping ratio zeta, as
    the housing's modal response to a force (the bilinear transform of
    s / (s^2 + 2 zeta w s + w^2), prewarped at f0)."""
    w = 2 * fs * np.tan(np.pi * f0 / fs)  # prewarped: the digital resonance at f0
    return scipy.signal.bilinear_zpk([0.0], np.roots([1.0, 2 * zeta * w, w * w]), w, fs)


def test_the_modes_a_healthy_background_rings_are_found():
    """White noise (the machine's background) through three housing modes at 1.7, 2.9 and
    3.6 kHz (damping 2-5 %), with shaft harmonics on top, 5 s at 12 kHz: the three most
    prominent peaks are the three modes, within 1 % (a mode's peak sits within
    zeta^2 f0 of f0, and the Welch bin is 2.9 Hz)."""
    fs, rng = 12000.0, np.random.default_rng(0)
    t = np.arange(int(5 * fs)) / fs
    x = np.zeros_like(t)
    modes = [(1700.0, 0.03, 1.0), (2900.0, 0.05, 0.6), (3600.0, 0.02, 0.8)]
    for f0, zeta, gain in modes:
        z, p, k = _resonator(f0, zeta, fs)
        x += gain * scipy.signal.sosfilt(scipy.signal.zpk2sos(z, p, k),
                                         rng.standard_normal(t.size))
    shaft = 1797 / 60
    x += sum(0.3 * np.sin(2 * np.pi * h * shaft * t) for h in range(1, 60))
    found = healthy_housing_modes(x, fs)
    assert len(found) == 3
    np.testing.assert_allclose(np.sort(found), [m[0] for m in modes], rtol=0.01)
    # ranked by prominence: the least damped mode, the sharpest hump, comes first
    assert found[0] == pytest.approx(3600.0, rel=0.01)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="at least 4096 samples"):
        healthy_housing_modes(np.zeros(100), 12000.0)
    with pytest.raises(ValueError, match="low_hz"):
        healthy_housing_modes(np.zeros(8192), 12000.0, low_hz=7000.0)


def test_the_cwru_rig_s_healthy_modes_are_what_its_healthy_recording_gives():
    """configs/rig/cwru_6205_de.yaml's healthy_modes are the identification on the
    project's excerpt of the healthy recording 97.mat, within one Welch bin."""
    from pathlib import Path

    import sim

    excerpt = np.load(Path(__file__).resolve().parents[1] / "data" / "cwru_97_de.npz")
    assert str(excerpt["condition"]) == "healthy"
    found = healthy_housing_modes(excerpt["signal"], float(excerpt["fs"]))
    stored = sim.load_rig("cwru_6205_de").healthy_modes
    bin_hz = float(excerpt["fs"]) / 4096
    np.testing.assert_allclose(stored, found, atol=bin_hz)
    assert sim.load_rig("mfpt").healthy_modes == ()  # no healthy MFPT recording is held


def test_a_bad_healthy_modes_field_is_refused(tmp_path, monkeypatch):
    import shutil

    import sim
    import sim.rig

    shutil.copy(sim.rig.rig_dir() / "cwru_6205_de.yaml", tmp_path / "bad.yaml")
    text = (tmp_path / "bad.yaml").read_text().replace(
        "healthy_modes: [4936.5, 1051.8, 2997.1]", "healthy_modes: [4936.5, -3]")
    (tmp_path / "bad.yaml").write_text(text)
    monkeypatch.setattr(sim.rig, "rig_dir", lambda: tmp_path)
    with pytest.raises(sim.ParameterError, match=r"rig bad: healthy_modes = .*> 0 Hz"):
        sim.load_rig("bad")
