"""datasets.features and datasets.preprocess: torch-free, the whole record's spectrum, crops
and windows, normalization, and the one preprocessing path's settings and steps."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from datasets.features import (
    angle_domain,
    angle_samples,
    crop_start,
    normalize,
    record_log_spectrum,
    record_scalars,
    to_length,
    window_starts,
)
from datasets.preprocess import Preprocessor
from sim.analysis import angular_resample

REPO = Path(__file__).resolve().parents[2]
FS = 5120.0


def ias(n: int = 4096, seed: int = 0, speed: float = 20.0) -> np.ndarray:
    """A carrier IAS [rad/s]: the speed with a 1 % line and broadband noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    return speed * (1 + 0.01 * np.sin(2 * np.pi * 37.0 * t) + 0.002 * rng.standard_normal(n))


def test_preparing_records_does_not_import_torch():
    """A benchmark, a probe or a deployed reader can prepare records without torch."""
    code = ("import sys\n"
            "import numpy as np\n"
            "import datasets.features, datasets.healthy_reference\n"
            "from datasets.preprocess import Preprocessor\n"
            "x = 20.0 + 0.1 * np.sin(np.arange(2048) / 7.0)\n"
            "Preprocessor(fs=5120.0, order_domain=True, samples_per_rev=256, length=100,\n"
            "             normalize='standardize', scalars=['log_rms'],\n"
            "             record_spectrum={'nfft': 1024, 'bins': 64})(x)\n"
            "assert 'sim.analysis' in sys.modules\n"
            "print(sorted(m for m in sys.modules if m == 'torch' or m.startswith('torch.')))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True,
                         text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_the_record_spectrum_is_the_whole_records_periodogram_share():
    """A sine on a bin of the zero-padded grid: its bin holds (sum w)^2 / (nfft sum w^2) =
    2 n / (3 nfft) of the one-sided power for a Hann window of n samples (Parseval)."""
    n, nfft, k0 = 5000, 8192, 400
    x = 3.0 + np.sin(2 * np.pi * k0 / nfft * np.arange(n))
    spec = record_log_spectrum(x, nfft=nfft, bins=1024, floor_db=-60.0)
    assert spec.shape == (1024,) and spec.dtype == np.float32
    peak_db = spec[k0 - 1] * 60.0 - 60.0  # bin k is spec[k - 1]: DC left out
    assert abs(peak_db - 10 * np.log10(2 * n / (3 * nfft))) < 0.02
    assert int(np.argmax(spec)) == k0 - 1 and spec.min() == 0.0  # floored far from the line
    with pytest.raises(ValueError, match="record_spectrum.nfft = 4096: a record of 5000"):
        record_log_spectrum(x, nfft=4096, bins=100)


def test_the_whole_record_resolves_lines_that_a_two_revolution_segment_merges():
    """Lines at orders 11 and 11.5 (a race waviness beside the healthy line, as
    experiments/fault_lines.py finds them) in a record of 5 revolutions at 1024 samples a
    revolution: its own spectrum shows a dip of more than 10 dB between them; the network's
    2048-sample segments (bins of 0.5 orders) show none."""
    import torch

    from models.learned.cnn1d import WDCNN

    theta = np.arange(5 * 1024) / 1024  # revolutions
    x = np.sin(2 * np.pi * 11.0 * theta) + np.sin(2 * np.pi * 11.5 * theta + 1.0)
    whole = record_log_spectrum(x, nfft=8192, bins=512) * 60.0 - 60.0  # bins of 1/8 order
    at = {order: whole[int(order * 8) - 1] for order in (11.0, 11.25, 11.5)}
    assert at[11.25] < min(at[11.0], at[11.5]) - 10.0
    net = WDCNN(spectrum_bins=64, spectrum_segment=2048, spectrum_hop=256)
    welch = net.log_spectrum(torch.from_numpy(x)[None, None].float())[0, 0].numpy()
    assert abs(welch[21] - welch[22]) * 60.0 < 3.0  # orders 11 and 11.5: adjacent bins, one lobe


def test_normalize_modes():
    x = np.array([[1.0, 2.0, 3.0, 6.0], [4.0, 4.0, 4.0, 4.0]])
    z = normalize(x, "standardize")
    np.testing.assert_allclose(z[0], (x[0] - 3.0) / np.std(x[0]))
    np.testing.assert_array_equal(z[1], 0.0)  # a constant input: over 1, not 0
    np.testing.assert_allclose(normalize(x, "nominal")[0], x[0] / 3.0 - 1.0)
    none = normalize(x, "none")
    np.testing.assert_array_equal(none, x)
    assert none is not x and none.dtype == np.float64
    with pytest.raises(ValueError, match="normalize = 'z': accepted one of"):
        normalize(x, "z")


def test_crops_and_windows():
    assert crop_start(100, 40, "center") == 30 and crop_start(100, 40, None) == 0
    assert crop_start(100, None, "random") == 0  # no length: the whole record
    rng = np.random.default_rng(0)
    draws = {crop_start(100, 40, "random", rng) for _ in range(2000)}
    assert draws == set(range(61))  # every offset of the 61, none beyond
    with pytest.raises(ValueError, match="length = 101: accepted 1 <= length <= 100"):
        crop_start(100, 101)
    with pytest.raises(ValueError, match="crop = 'random' needs an rng"):
        crop_start(100, 40, "random")
    assert window_starts(1000, 300, 200).tolist() == [0, 200, 400, 600]
    assert window_starts(1000, 300).tolist() == [0, 300, 600]
    assert window_starts(1000, None).tolist() == [0] and window_starts(10, 20).size == 0


def test_a_record_fitted_to_a_length_is_cut_or_its_last_sample_repeated():
    x = np.arange(5.0)
    np.testing.assert_array_equal(to_length(x, 3), [0, 1, 2])
    np.testing.assert_array_equal(to_length(x, 7), [0, 1, 2, 3, 4, 4, 4])
    np.testing.assert_array_equal(to_length(x, 5), x)


def test_the_angle_domain_takes_the_record_as_its_own_reference():
    x = ias()
    y = angle_domain(x, FS, 512)
    np.testing.assert_array_equal(y, angular_resample(x, x, FS, 512)[1])
    assert y.size == angle_samples(x, FS, 512)
    revolutions = np.trapezoid(x, dx=1 / FS) / (2 * np.pi)
    assert abs(y.size - 512 * revolutions) <= 1
    with pytest.raises(ValueError, match="IAS is <= 0 rad/s somewhere"):
        angle_domain(x - 30.0, FS, 512)


def test_the_preprocessor_is_record_then_starts_then_cut():
    """__call__ is the three steps; scalars are of the whole measured record in time, the
    spectrum of the whole resampled record, each input a window of the centre crop."""
    x = ias(seed=1)
    pre = Preprocessor(fs=FS, order_domain=True, samples_per_rev=512, length=400,
                       window=128, hop=64, normalize="standardize",
                       scalars=["mean_speed", "log_rms", "load_torque"],
                       record_spectrum={"nfft": 2048, "bins": 100})
    inputs, extras = pre(x, (900.0, 60.0))
    y = angular_resample(x, x, FS, 512)[1]
    start = (y.size - 400) // 2
    expected = [normalize(y[start + s:start + s + 128], "standardize") for s in (0, 64, 128,
                                                                                 192, 256)]
    assert inputs.dtype == np.float32 and inputs.shape == (5, 128)
    np.testing.assert_array_equal(inputs, np.asarray(expected, np.float32))
    np.testing.assert_array_equal(extras["scalars"], record_scalars(
        x, pre.scalars, 60.0).astype(np.float32))
    np.testing.assert_array_equal(extras["record_spectrum"],
                                  record_log_spectrum(y, nfft=2048, bins=100))
    # A random crop is drawn once per record, from the rng given.
    random = pre.replace(crop="random")
    a, _ = random(x, (900.0, 60.0), rng=np.random.default_rng(4))
    b, _ = random(x, (900.0, 60.0), rng=np.random.default_rng(4))
    np.testing.assert_array_equal(a, b)
    offset = crop_start(y.size, 400, "random", np.random.default_rng(4))
    np.testing.assert_array_equal(a[1], normalize(y[offset + 64:offset + 192], "standardize")
                                  .astype(np.float32))
    # n_samples fixes the record's length in the domain before its spectrum.
    fitted = pre.record(x, (900.0, 60.0), n_samples=y.size + 3)
    assert fitted.signal.size == y.size + 3 and fitted.signal[-1] == y[-1]
    np.testing.assert_array_equal(fitted.extras["record_spectrum"], record_log_spectrum(
        to_length(y, y.size + 3), nfft=2048, bins=100))


def test_the_time_domain_with_no_crop_or_window_is_the_whole_record():
    x = ias(n=1000)
    inputs, extras = Preprocessor(fs=FS)(x)
    assert extras == {} and inputs.shape == (1, 1000)
    np.testing.assert_array_equal(inputs[0], x.astype(np.float32))


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"fs": 0.0}, "fs = 0.0: accepted a sampling rate > 0 Hz"),
    ({"samples_per_rev": 1}, "samples_per_rev = 1: accepted an integer >= 2"),
    ({"normalize": "zscore"}, "normalize = 'zscore': accepted one of"),
    ({"crop": "left"}, "crop = 'left': accepted one of"),
    ({"length": 0}, r"length = 0: accepted an integer >= 1 \(samples\)"),
    ({"length": 10, "order_domain": True, "window": 11},
     r"window = 11: accepted 1 <= window <= 10 \(length\)"),
    ({"hop": 3}, "hop = 3 needs window"),
    ({"window": 8, "hop": 0}, r"hop = 0: accepted an integer >= 1 \(samples between"),
    ({"scalars": ["rpm"]}, r"scalars = \['rpm'\]: accepted distinct names"),
    ({"record_spectrum": {"nfft": 16, "bins": 9}}, "record_spectrum.bins = 9"),
])
def test_bad_settings_raise_naming_the_field(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Preprocessor(**{"fs": FS, **kwargs})


def test_a_record_read_against_its_own_stored_reference():
    """StoredReference: the second row is the record's absolute spectrum minus its own
    reference's, in units of |floor_db|: zero against itself, and a line 6.02 dB above the
    reference's (twice its amplitude) stands at 6.02 / 60 in its bin."""
    from datasets.healthy_reference import StoredReference, reference_from_dict

    spec = {"nfft": 4096, "bins": 256, "floor_db": -60.0}
    stored = StoredReference(spec, False, 1024)
    pre = Preprocessor(fs=FS, record_spectrum=spec, healthy_reference=stored.to_dict())
    assert pre.stored_reference and pre.healthy_reference == stored
    assert reference_from_dict(stored.to_dict()) == stored
    t = np.arange(4096) / FS
    tone = 40.0 * FS / 4096  # on bin 40 (bins 1..256 are kept: row index 39)
    record = 20.0 + 0.2 * np.sin(2 * np.pi * tone * t) + 0.01 * np.sin(2 * np.pi * 300.0 * t)
    reference = 20.0 + 0.1 * np.sin(2 * np.pi * tone * t) + 0.01 * np.sin(2 * np.pi * 300.0 * t)
    _, own = pre(record, reference=record)
    np.testing.assert_array_equal(own["record_spectrum"][1], 0.0)
    _, against = pre(record, reference=reference)
    rows = against["record_spectrum"]
    assert rows.shape == (2, 256)
    np.testing.assert_array_equal(rows[0], own["record_spectrum"][0])  # row 0: the record's
    assert rows[1][39] == pytest.approx(20 * np.log10(2.0) / 60.0, abs=1e-4)
    assert abs(rows[1][239]) < 1e-4  # the 300 Hz line (bin 240), alike in both: 0
    with pytest.raises(ValueError, match="reference: accepted the record's own healthy "
                                         "reference exactly when healthy_reference is a "
                                         "StoredReference"):
        pre(record)
    with pytest.raises(ValueError, match=r"\(it is NoneType\)"):
        Preprocessor(fs=FS, record_spectrum=spec)(record, reference=record)
    with pytest.raises(ValueError, match="healthy_reference: made with order_domain = False"):
        Preprocessor(fs=FS, record_spectrum=spec, healthy_reference=stored, order_domain=True)


def test_what_a_record_needs_of_its_operating_condition():
    from datasets.healthy_reference import HealthyReference

    spec = {"nfft": 8192, "bins": 64, "floor_db": -60.0}
    reference = HealthyReference([[900.0, 60.0]], np.zeros((1, 64)), spec, False, 1024)
    pre = Preprocessor(fs=FS, record_spectrum=spec, healthy_reference=reference.to_dict())
    assert isinstance(pre.healthy_reference, HealthyReference)
    _, extras = pre(ias(), (900.0, 60.0))
    assert extras["record_spectrum"].shape == (2, 64)
    with pytest.raises(ValueError, match="healthy_reference: the records' operating "
                                         "conditions are needed"):
        pre(ias())
    with pytest.raises(ValueError, match=r"\(700 rpm, 60 N m\): the healthy reference holds"):
        pre.check_conditions([[900.0, 60.0], [700.0, 60.0]])
    with pytest.raises(ValueError, match="'load_torque' needs the records' operating"):
        Preprocessor(fs=FS, scalars=["load_torque"])(ias())
    with pytest.raises(ValueError, match="healthy_reference: made with order_domain = False"):
        Preprocessor(fs=FS, record_spectrum=spec, healthy_reference=reference,
                     order_domain=True)
    with pytest.raises(ValueError, match="length = 5000: accepted 1 <= length <= 4096 "
                                         r"\(samples of the record\)"):
        Preprocessor(fs=FS, length=5000)(ias())


def test_the_level_against_the_reference_does_not_grow_with_speed():
    """log_rms_re_reference: log10 of the record's fluctuation RMS over its reference's;
    the same record and reference both scaled (as the IAS's fluctuation grows with speed)
    keep it, while log_rms moves; without a reference it is refused, naming the setting."""
    from datasets.healthy_reference import StoredReference

    t = np.arange(4096) / FS
    reference = 20.0 + 0.1 * np.sin(2 * np.pi * 300.0 * t)
    record = 20.0 + 0.2 * np.sin(2 * np.pi * 300.0 * t)
    names = ["log_rms", "log_rms_re_reference"]
    slow = record_scalars(record, names, reference=reference)
    assert slow[1] == pytest.approx(np.log10(2.0), abs=1e-12)
    fast = record_scalars(2 * record, names, reference=2 * reference)
    assert fast[1] == pytest.approx(slow[1], abs=1e-12)
    assert fast[0] == pytest.approx(slow[0] + np.log10(2.0), abs=1e-12)
    spec = {"nfft": 4096, "bins": 64, "floor_db": -60.0}
    pre = Preprocessor(fs=FS, record_spectrum=spec, scalars=names,
                       healthy_reference=StoredReference(spec, False, 1024).to_dict())
    _, extras = pre(record, reference=reference)
    np.testing.assert_array_equal(extras["scalars"], slow.astype(np.float32))
    with pytest.raises(ValueError, match="log_rms_re_reference'.: needs each record's healthy "
                                         r"reference \(data.healthy_reference=stored\)"):
        record_scalars(record, names)


def test_a_window_paired_with_its_reference_s_keeps_the_reference_s_level():
    """normalize_pair: standardize divides both by the input's own deviation (a reference
    half as strong stays half as strong), nominal and none treat each alone; a Preprocessor
    with reference_channel cuts the pair at each start and needs a StoredReference."""
    from datasets.features import normalize_pair
    from datasets.healthy_reference import StoredReference

    t = np.arange(4096) / FS
    record = 20.0 + 0.2 * np.sin(2 * np.pi * 300.0 * t)
    reference = 19.0 + 0.1 * np.sin(2 * np.pi * 300.0 * t)
    pair = normalize_pair(record, reference, "standardize")
    assert pair.shape == (2, 4096)
    np.testing.assert_allclose(pair[0], normalize(record, "standardize"), atol=1e-12)
    assert pair[1].std() == pytest.approx(0.5, rel=1e-9) and abs(pair[1].mean()) < 1e-12
    np.testing.assert_allclose(normalize_pair(record, reference, "nominal")[1],
                               normalize(reference, "nominal"), atol=1e-15)
    spec = {"nfft": 4096, "bins": 64, "floor_db": -60.0}
    stored = StoredReference(spec, False, 1024).to_dict()
    pre = Preprocessor(fs=FS, record_spectrum=spec, healthy_reference=stored, length=1024,
                       window=512, hop=256, normalize="standardize", reference_channel=True)
    inputs, _ = pre(record, reference=reference)
    assert inputs.shape == (3, 2, 512)
    start = (4096 - 1024) // 2 + 256
    np.testing.assert_allclose(inputs[1], normalize_pair(record[start:start + 512],
                                                         reference[start:start + 512],
                                                         "standardize"), atol=1e-6)
    with pytest.raises(ValueError, match="reference_channel = True reads each record's own "
                                         "healthy reference: accepted with a StoredReference"):
        Preprocessor(fs=FS, reference_channel=True)
