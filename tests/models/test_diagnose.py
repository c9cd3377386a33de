"""models.diagnose and its parts (models.recordings.read, models.recordings.setup,
models.classical.line_test): verdicts on real recordings, every input format, bad input, and
agreement with the envelope baseline.

The real recordings are the excerpts in tests/data/ (see its README). A fault family
is reported when its line clears the command's threshold (ALPHA = 0.01, see
models/classical/line_test.py); the test asks in addition that each known fault clear it
by ``MARGIN_DB``, chosen once for all files: 3 dB, a factor 2 in line power,
so that a drift of the analysis is caught before it flips a verdict.
"""

import functools
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.io
import scipy.stats

import sim
from models.base import Records
from models.classical import line_test
from models.classical.envelope import carrier_frequencies, family_features
from models.recordings import diagnose
from models.recordings.diagnose import diagnose_file
from models.recordings.read import InputError, read_recording
from models.recordings.setup import setup
from sim import PARTS, analysis

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
MARGIN_DB = 3.0
BEARINGS = {"cwru": "cwru_6205_de", "mfpt": "mfpt"}


@functools.cache
def report_of(name: str) -> dict:
    return diagnose_file(DATA / f"{name}.npz", bearing=BEARINGS[name.split("_")[0]],
                         figure=False)


@pytest.mark.parametrize("name, expected", [
    ("cwru_97_de", []),                 # healthy
    ("cwru_105_de", ["inner"]),
    ("cwru_130_de", ["outer"]),
    ("mfpt_inner", ["inner"]),
    ("mfpt_outer", ["outer"]),
])
def test_real_recordings_get_their_known_verdict(name, expected):
    r = report_of(name)
    assert r["faults"] == expected, {k: v["margin_db"] for k, v in r["families"].items()
                                     if k != "cage"}
    for part in expected:
        e = r["families"][part]
        assert e["margin_db"] >= MARGIN_DB, e
        df = r["method"]["resolution_hz"]
        assert abs(e["found_hz"] - e["frequency_hz"]) <= line_test.SLIP * e["frequency_hz"] + df


def test_the_cwru_ball_record_is_reported_as_no_race_fault():
    # What the command finds in 118.mat (docs/REAL_DATA.md): no ball line above its
    # threshold, and, as its README demands, never an inner- or outer-race fault.
    r = report_of("cwru_118_de")
    assert r["faults"] == [], {k: v["margin_db"] for k, v in r["families"].items()}
    assert r["band"]["prewhitening"] == "cepstrum"


def test_without_prewhitening_the_ball_record_shows_an_outer_race_line():
    # The reason for prewhitening (models/classical/line_test.py, step 1): in the band of largest
    # spectral kurtosis of the raw signal, 118.mat's line at BPFO clears the threshold,
    # while the known faults keep their verdicts.
    raw = {name: diagnose_file(DATA / f"{name}.npz", bearing=BEARINGS[name.split("_")[0]],
                               prewhiten="none", figure=False)
           for name in ("cwru_118_de", "cwru_105_de", "cwru_130_de")}
    assert raw["cwru_118_de"]["faults"] == ["outer"]
    assert raw["cwru_118_de"]["band"]["low_hz"] is not None  # a kurtogram band
    assert raw["cwru_105_de"]["faults"] == ["inner"]
    assert raw["cwru_130_de"]["faults"] == ["outer"]


def test_the_report_gives_the_published_orders_and_is_plain_json():
    r = report_of("cwru_105_de")
    k = r["families"]
    assert k["inner"]["order"] == pytest.approx(5.4152, rel=1e-4)
    assert k["outer"]["order"] == pytest.approx(3.5848, rel=1e-4)
    assert r["shaft"]["rpm"] == pytest.approx(1797)
    json.loads(json.dumps(r, allow_nan=False))


# --------------------------------------------------------------------------- synthetic

def _impacts(rate, fs, duration, resonance, rng, jitter=0.01, snr_amp=1.0):
    """Decaying resonance bursts at ``rate`` (period jittered by ``jitter``) plus noise."""
    n = int(duration * fs)
    t = np.arange(int(0.01 * fs)) / fs
    burst = np.exp(-800 * t) * np.sin(2 * np.pi * resonance * t)
    x = np.zeros(n)
    at = 0.0
    while at < duration - 0.011:
        i = int(at * fs)
        x[i:i + burst.size] += burst
        at += (1 + jitter * rng.standard_normal()) / rate
    return snr_amp * x + 0.1 * rng.standard_normal(n)


def test_spectral_kurtosis_of_noise_a_sine_and_impacts():
    rng = np.random.default_rng(0)
    fs = 12000.0
    assert abs(analysis.spectral_kurtosis(rng.standard_normal(2 ** 17), fs)) < 0.05
    sine = np.sin(2 * np.pi * 1000 * np.arange(2 ** 16) / fs)
    assert analysis.spectral_kurtosis(sine, fs, (500, 1500)) == pytest.approx(-1, abs=0.01)
    x = _impacts(107.0, fs, 3.0, 3500.0, rng)
    (lo, hi), sk, cands = analysis.kurtogram_band(x, fs, min_bandwidth=500,
                                                  min_frequency=500)
    assert lo < 3500 < hi and sk > 1 and sk == cands[:, 2].max()
    assert np.all(cands[:, 1] - cands[:, 0] >= 500) and np.all(cands[:, 0] >= 500)
    with pytest.raises(ValueError, match="no band"):
        analysis.kurtogram_band(x, fs, min_bandwidth=6000)


def test_prewhitening_flattens_tones_and_resonances_and_keeps_the_impacts():
    # Impacts ringing a 3.5 kHz resonance under two tones 30x and 20x their level:
    # raw, the tones make the signal sub-Gaussian and bury the impact rate in the
    # envelope; prewhitened, the amplitude spectrum is flat, the ring-down is undone
    # (more impulsive than the impacts themselves) and the rate stands out.
    rng = np.random.default_rng(3)
    fs, rate = 12000.0, 107.0
    impacts = _impacts(rate, fs, 3.0, 3500.0, rng)
    t = np.arange(impacts.size) / fs
    x = impacts + 30 * np.sin(2 * np.pi * 29.95 * t) + 20 * np.sin(2 * np.pi * 1200 * t + 1)
    y = analysis.prewhiten(x)
    np.testing.assert_allclose(np.abs(np.fft.rfft(y))[1:], 1.0, rtol=1e-9)
    assert abs(y.mean()) < 1e-12
    assert scipy.stats.kurtosis(x) < 0 < scipy.stats.kurtosis(impacts) < \
        scipy.stats.kurtosis(y)
    strength = {}
    for name, signal in (("raw", x), ("white", y)):
        f, p = analysis.envelope_spectrum(signal, fs)
        strength[name] = line_test.line_strength(f, p, rate)[0]
    assert strength["white"] > 20 > strength["raw"] + 10


def test_synthetic_outer_race_impacts_are_found_and_noise_is_not(tmp_path):
    rng = np.random.default_rng(1)
    fs, shaft = 12000.0, 30.0
    bpfo = 3.5848 * shaft * 0.99  # 1 % slip
    path = tmp_path / "outer.npz"
    np.savez(path, signal=_impacts(bpfo, fs, 4.0, 3500.0, rng), fs=fs, shaft_hz=shaft)
    r = diagnose_file(path, bearing="cwru_6205_de", figure=False)
    assert r["faults"] == ["outer"]
    assert r["families"]["outer"]["offset_percent"] == pytest.approx(-1, abs=0.2)
    np.savez(path, signal=rng.standard_normal(int(4 * fs)), fs=fs, shaft_hz=shaft)
    assert diagnose_file(path, bearing="cwru_6205_de", figure=False)["faults"] == []


def test_the_noise_threshold_holds_its_false_alarm_rate():
    # Independent noise records, one window each: the fraction whose strongest line
    # beats the threshold must be about alpha (at most, the Hann window correlating
    # neighbouring lines).
    rng = np.random.default_rng(2)
    fs, f0, trials = 2000.0, 100.0, 400
    hits = {0.3: 0, 0.05: 0}
    for _ in range(trials):
        f, p = analysis.envelope_spectrum(rng.standard_normal(2 ** 13), fs, (300, 700))
        s, _, n = line_test.line_strength(f, p, f0)
        for alpha in hits:
            hits[alpha] += s > line_test.noise_threshold_db(n, alpha)
    # binomial: 0.3 +- 0.023, 0.05 +- 0.011 (one sigma)
    assert 0.2 < hits[0.3] / trials < 0.36
    assert hits[0.05] / trials < 0.085
    assert line_test.noise_p_value(line_test.noise_threshold_db(50, 0.01), 50) == \
        pytest.approx(0.01)


# --------------------------------------------------------------------------- formats

def _excerpt(name):
    with np.load(DATA / f"{name}.npz") as d:
        return {k: d[k] for k in d.files}


def test_cwru_layout_mat_file_is_read_like_the_original(tmp_path):
    d = _excerpt("cwru_130_de")
    path = tmp_path / "130.mat"
    x = d["signal"].astype(float)[:, None]
    scipy.io.savemat(path, {"X130_DE_time": x, "X130_FE_time": 0.5 * x,
                            "X130_BA_time": 0.1 * x, "X130RPM": np.array([[1796]], np.uint16)})
    rec = read_recording(path)
    assert rec.variable == "X130_DE_time" and rec.fs is None
    assert rec.shaft_hz == pytest.approx(1796 / 60) and rec.quantity == "acceleration"
    with pytest.raises(InputError, match="no sampling rate"):
        setup(rec, bearing="cwru_6205_de")
    r = diagnose_file(path, fs=12000.0, bearing="cwru_6205_de", out=tmp_path)
    npz = report_of("cwru_130_de")
    assert r["faults"] == npz["faults"] == ["outer"]
    assert r["families"]["outer"]["strength_db"] == pytest.approx(
        npz["families"]["outer"]["strength_db"], abs=1e-9)
    assert Path(r["figure"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    fe = read_recording(path, variable="X130_FE_time")
    np.testing.assert_allclose(fe.signal, 0.5 * x.ravel())


def test_mfpt_layout_struct_gives_signal_rate_and_speed(tmp_path):
    d = _excerpt("mfpt_inner")
    path = tmp_path / "InnerRaceFault.mat"
    scipy.io.savemat(path, {"bearing": {"gs": d["signal"].astype(float)[:, None],
                                        "sr": np.array([[48828]], np.uint16),
                                        "rate": np.array([[25]], np.uint8), "load": "0"}})
    rec = read_recording(path)
    assert rec.variable == "bearing.gs" and rec.fs == 48828 and rec.shaft_hz == 25
    su = setup(rec, bearing="mfpt")
    assert su.kinematics.bpfi == pytest.approx(118.875, abs=1e-3)


def test_npy_csv_and_npz_inputs(tmp_path):
    x = _excerpt("cwru_105_de")["signal"].astype(float)[:12000]  # 1 s
    np.save(tmp_path / "x.npy", x)
    rec = read_recording(tmp_path / "x.npy")
    assert rec.fs is None and rec.shaft_hz is None
    su = setup(rec, fs=12000.0, shaft_rpm=1797, bearing="cwru_6205_de")
    assert su.shaft["hz"] == pytest.approx(29.95)
    t = np.arange(x.size) / 12000.0
    np.savetxt(tmp_path / "x.csv", np.column_stack([t, x, -x]), delimiter=",",
               header="time,accel_a,accel_b", comments="")
    with pytest.raises(InputError, match="several signals"):
        read_recording(tmp_path / "x.csv")
    rec = read_recording(tmp_path / "x.csv", variable="accel_b")
    assert rec.fs == pytest.approx(12000.0, rel=1e-6)
    np.testing.assert_allclose(rec.signal, -x, rtol=1e-6)
    np.savez(tmp_path / "two.npz", a=x, b=x, fs=12000.0, rpm=1797.0)
    rec = read_recording(tmp_path / "two.npz", variable="b")
    assert rec.fs == 12000.0 and rec.shaft_hz == pytest.approx(29.95)


def test_a_custom_bearing_and_turning_races(tmp_path):
    rec = read_recording(DATA / "cwru_105_de.npz")
    custom = setup(rec, balls=9, ball_d=0.3126 * 0.0254, pitch_d=1.537 * 0.0254)
    named = setup(rec, bearing="cwru_6205_de")
    assert custom.kinematics.bpfi == pytest.approx(named.kinematics.bpfi)
    outer = setup(rec, bearing="cwru_6205_de", turning="outer")
    assert outer.kinematics.cage == pytest.approx(
        named.kinematics.reference_hz - named.kinematics.cage)
    both = setup(rec, bearing="cwru_6205_de", turning="both", outer_hz=10.0)
    assert both.kinematics.bpfo == pytest.approx(named.kinematics.bpfo * (29.95 - 10) / 29.95)


def test_a_simulation_record_is_judged_with_the_envelope_baselines_numbers(tmp_path):
    from sim.record import write_record

    case = sim.Case(signal=sim.Signal(duration=2.0, settle_time=0.3))
    path = write_record(tmp_path / "healthy.h5", sim.simulate(case))
    r = diagnose_file(path, figure=False)
    ias = sim.record.read_record(path).channels["carrier_ias"]
    assert r["recording"]["quantity"] == "ias" and r["band"]["low_hz"] is None
    freqs = carrier_frequencies(case, float(ias.mean()))
    k = r["families"]
    for part, attr in (("outer", "bpfo"), ("inner", "bpfi"), ("ball", "bsf")):
        assert k[part]["frequency_hz"] == pytest.approx(getattr(freqs, attr), rel=1e-12)
    assert r["shaft"]["hz"] == pytest.approx(freqs.carrier, rel=1e-12)
    _assert_baseline_levels(r, ias[None, :], case.signal.fs, case)


def _assert_baseline_levels(report, signals, fs, case):
    levels = family_features(Records(signals=signals, fs=fs), case)["levels"]
    for c, part in enumerate(PARTS):
        ours = [math.nan if v is None else v for v in report["families"][part]["harmonics_db"]]
        theirs = [v if v != 0 else math.nan for v in levels[0, c, 0, :, 0]]
        np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-9)


def test_a_dataset_row_is_judged_with_the_envelope_baselines_numbers(single_fault_dataset):
    from datasets.store import load_arrays

    with pytest.raises(InputError, match="--row"):
        diagnose_file(single_fault_dataset, figure=False)
    with pytest.raises(InputError, match="--row 9999"):
        diagnose_file(single_fault_dataset, row=9999, figure=False)
    data = load_arrays(single_fault_dataset, rows=[5])
    r = diagnose_file(single_fault_dataset, row=5, figure=False)
    assert r["recording"]["variable"] == "signals[5]"
    _assert_baseline_levels(r, data["signals"], data["fs"], data["base_case"])


# --------------------------------------------------------------------------- bad input

BAD = [
    ({"path": "missing.npz"}, "no such file"),
    ({"path": "garbage.mat", "bearing": "cwru_6205_de"}, "cannot be read as a MATLAB file"),
    ({"path": "garbage.h5"}, "cannot be read as an HDF5 file"),
    ({"path": "x.wav", "bearing": "cwru_6205_de"}, "unknown file type"),
    ({"variable": "nope", "bearing": "cwru_6205_de"}, "no variable 'nope'"),
    ({"path": "x.npy", "bearing": "cwru_6205_de", "shaft_hz": 30.0}, "no sampling rate"),
    ({"path": "x.npy", "bearing": "cwru_6205_de", "fs": 12000.0}, "no shaft speed"),
    ({"path": "short.npz", "bearing": "cwru_6205_de"}, "periods of the lowest fault"),
    ({"balls": 9, "ball_d": 0.04, "pitch_d": 0.039}, "impossible bearing.*pitch_diameter"),
    ({"balls": 2, "ball_d": 0.008, "pitch_d": 0.039}, "impossible bearing.*n_balls"),
    ({"balls": 9, "ball_d": 0.008}, "needs --pitch-d"),
    ({"bearing": "skf_9999"}, "--bearing 'skf_9999': accepted one of cwru_6205_de, mfpt"),
    ({}, "no bearing"),
    ({"bearing": "cwru_6205_de", "balls": 9}, "not both"),
    ({"bearing": "cwru_6205_de", "fs": 500.0}, "too low"),
    ({"bearing": "cwru_6205_de", "fs": -1.0}, "--fs"),
    ({"bearing": "cwru_6205_de", "shaft_hz": 0.0}, "--shaft-hz"),
    ({"bearing": "cwru_6205_de", "turning": "both"}, "--outer-hz"),
    ({"bearing": "cwru_6205_de", "band": (5000.0, 7000.0)}, "--band"),
    ({"bearing": "cwru_6205_de", "prewhiten": "wiener"}, "prewhiten.*cepstrum, none"),
]


@pytest.mark.parametrize("options, match", BAD)
def test_bad_input_raises_before_any_analysis(options, match, tmp_path, monkeypatch):
    (tmp_path / "garbage.mat").write_bytes(b"not a mat file at all" * 10)
    (tmp_path / "garbage.h5").write_bytes(b"not an hdf5 file" * 10)
    (tmp_path / "x.wav").write_bytes(b"RIFF")
    np.save(tmp_path / "x.npy", np.zeros(20000))
    np.savez(tmp_path / "short.npz", signal=np.ones(1200), fs=12000.0, rpm=1797.0)
    monkeypatch.setattr(diagnose, "analyse", lambda *a, **k: pytest.fail("analysed"))
    options = dict(options)
    path = tmp_path / options.pop("path") if "path" in options else DATA / "cwru_105_de.npz"
    with pytest.raises(InputError, match=match):
        diagnose_file(path, figure=False, **options)


def test_the_command_exits_2_with_one_line_on_bad_input(capsys):
    assert diagnose.main([str(DATA / "cwru_105_de.npz"), "--balls", "2", "--ball-d", "0.01",
                          "--pitch-d", "0.04", "--no-figure"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("diagnose: error: impossible bearing") and err.count("\n") == 1
    assert diagnose.main([str(DATA / "nope.mat"), "--bearing", "mfpt"]) == 2
    assert "no such file" in capsys.readouterr().err


def test_python_m_models_diagnose_prints_json_and_writes_the_figure(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "models.diagnose", str(DATA / "mfpt_outer.npz"), "--bearing",
         "mfpt", "--json", "--out", str(tmp_path)],
        cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    r = json.loads(run.stdout)
    assert r["faults"] == ["outer"] and r["verdict"] == "outer race fault"
    assert Path(r["figure"]) == tmp_path / "mfpt_outer_envelope.png"
    assert Path(r["figure"]).stat().st_size > 10_000
    table = diagnose.format_report(r)
    assert "outer race" in table and "FAULT" in table


def test_models_diagnose_still_offers_the_calls_callers_import_from_it():
    # The readers and the setup moved to modules of their own; callers of
    # models.diagnose keep working.
    from models import errors
    from models.recordings import read
    from models.recordings import setup as setup_module

    assert diagnose.read_recording is read.read_recording
    assert diagnose.setup is setup_module.setup
    assert diagnose.InputError is read.InputError is errors.InputError
