"""The loader's measurement (datasets.measurement) and IASDataset's schema-2 options."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from datasets.healthy_reference import stored_config
from datasets.measurement import FileEncoder
from datasets.torch_dataset import IASDataset
from datasets.units import unit_line_errors, unit_mounting_angle


def _row(path, name, row):
    with h5py.File(path, "r") as f:
        return f[name][row]


def test_the_default_serves_the_true_ias(tiny_dataset):
    ds = IASDataset(tiny_dataset)
    clean, served = ds.measured(3)
    np.testing.assert_array_equal(served, clean)
    assert ds.measure is False and ds.snr_on == "record"


def test_measure_is_the_units_encoder_on_the_true_ias(tiny_dataset):
    from sim.encoder import error_rms, measure

    config = stored_config(tiny_dataset)
    encoder = FileEncoder(config).encoder
    ds = IASDataset(tiny_dataset, measure=True)
    for record in (0, 5):
        clean, served = ds.measured(record)
        unit = int(_row(tiny_dataset, "records/unit", record))
        nominal = float(_row(tiny_dataset, "records/nominal_speed", record))
        theta0 = (unit_mounting_angle(config, unit)
                  + nominal * config.base_case().signal.settle_time) % (2 * np.pi)
        expected = measure(clean, ds.fs, encoder, line_errors=unit_line_errors(config, unit),
                           rng=np.random.default_rng(int(_row(tiny_dataset,
                                                             "records/encoder_seed", record))),
                           theta0=theta0).ias
        np.testing.assert_array_equal(served, expected)
        np.testing.assert_array_equal(ds.measured(record)[1], served)  # the same every time
        # what the encoder adds: more than nothing, of the order of its error budget
        error = (served - clean)[64:-64]
        budget = error_rms(nominal, encoder).total
        assert 0 < np.std(error) < 5 * budget
    item = ds[0]["signal"].numpy()[0]
    np.testing.assert_allclose(item, ds.measured(0)[1].astype(np.float32))


def test_snr_on_the_reference_sets_the_noise_on_the_units_healthy_power(tiny_dataset):
    snr = 6.0
    ds = IASDataset(tiny_dataset, snr_db=snr, snr_on="reference", noise_seed=2)
    own = IASDataset(tiny_dataset, snr_db=snr, noise_seed=2)
    with h5py.File(tiny_dataset, "r") as f:
        kinds = f["labels/kinds"][:]
    faulty = int(np.flatnonzero(kinds.sum(axis=1) > 0)[0])
    clean, noisy = ds.measured(faulty)
    ref = ds.read_reference(faulty)
    expected = np.var(ref) / 10 ** (snr / 10)
    assert np.var(noisy - clean) == pytest.approx(expected, rel=0.15)
    _, theirs = own.measured(faulty)
    assert np.var(theirs - clean) == pytest.approx(np.var(clean) / 10 ** (snr / 10), rel=0.15)
    # and with measure, on the measured reference (its own jitter seed): the recipe's path
    both = IASDataset(tiny_dataset, snr_db=snr, snr_on="reference", measure=True,
                      noise_seed=2)
    plain = IASDataset(tiny_dataset, measure=True)
    ratios = [np.var(both.measured(r)[1] - plain.measured(r)[1])
              / (np.var(_measured_reference(plain, r)) / 10 ** (snr / 10))
              for r in range(len(kinds))]
    # One record's noise power scatters by sqrt(2 / 2048) = 3 %, the mean of eight by 1 %;
    # the true reference's power is 8 % to 170 % above the measured one's on these records.
    assert np.all(np.abs(np.subtract(ratios, 1)) < 0.12) and abs(np.mean(ratios) - 1) < 0.04


def _measured_reference(ds, record):
    """A record's healthy reference as its unit's encoder measures it (its own seed)."""
    return FileEncoder.of_file(ds.paths[0]).measure(
        ds.read_reference(record), ds.fs, int(ds.table.unit[record]),
        float(ds.table.nominal_speed[record]), int(ds.table.reference_encoder_seed[record]))


def _stored(path, **kwargs):
    """The loader as data=benchmark_schema2 builds it: measured, each record read against
    its own stored reference (which gets the noise of the record's sensor, measured)."""
    from datasets.healthy_reference import StoredReference

    spectrum = {"nfft": 2048, "bins": 128, "floor_db": -80.0}
    return IASDataset(path, measure=True, record_spectrum=spectrum,
                      healthy_reference=StoredReference(spectrum, False, 1024), **kwargs)


@pytest.mark.parametrize("snr_on", ["reference", "record"])
def test_a_stored_reference_gets_noise_of_its_own_at_the_records_noise_power(tiny_dataset,
                                                                            snr_on):
    """The same sensor, another run: the reference's noise has the power the record's has
    (the measured reference's, or the measured record's, over 10^(SNR/10)), from a stream
    independent of the record's."""
    snr = 3.0
    noisy = _stored(tiny_dataset, snr_db=snr, snr_on=snr_on, noise_seed=4)
    clean = _stored(tiny_dataset)
    powers, correlations = [], []
    for r in range(len(clean.records)):
        _, x, ref = clean._measured(r)
        _, x_noisy, ref_noisy = noisy._measured(r)
        np.testing.assert_array_equal(ref, _measured_reference(clean, r))
        on = ref if snr_on == "reference" else x
        expected = np.var(on) / 10 ** (snr / 10)
        powers += [np.var(x_noisy - x) / expected, np.var(ref_noisy - ref) / expected]
        correlations.append(np.corrcoef(x_noisy - x, ref_noisy - ref)[0, 1])
    # 2048 samples a record: a noise power scatters by 3 %, a correlation by 0.022 (the
    # means over eight records by 1 % and 0.008)
    assert np.all(np.abs(np.subtract(powers, 1)) < 0.12) and abs(np.mean(powers) - 1) < 0.04
    assert np.all(np.abs(correlations) < 0.1) and abs(np.mean(correlations)) < 0.035


def test_train_time_noise_is_the_benchmarks_for_the_same_record_and_snr(tiny_dataset,
                                                                       tmp_path, monkeypatch):
    """data=benchmark_schema2 (measured, noise on the stored reference) and
    ``diagnosis.py --measured --noise-on reference`` add noise of one power to a record and
    to its reference at one SNR: a method tuned on one is scored on the same noise."""
    from tests.conftest import load_benchmark

    bench = load_benchmark("diagnosis")
    seen = {}

    class Spy:  # keeps every record it is fitted on or asked about, with its reference
        def fit(self, records, labels):
            seen.update(self.keep(records))
            return self

        def predict(self, records):
            from models.base import Diagnosis

            seen.update(self.keep(records))
            none = np.zeros((len(records.signals), 6), bool)
            return Diagnosis(kinds=none, scores=none.astype(float),
                             contributions=none.astype(float))

        @staticmethod
        def keep(records):  # each row named by the measured record it is nearest to
            return {int(np.argmin([np.mean((x - c) ** 2) for c in measured])): (x, ref)
                    for x, ref in zip(records.signals, records.references, strict=True)}

    clean = _stored(tiny_dataset)
    measured = [clean._measured(r)[1] for r in range(len(clean.records))]
    monkeypatch.setattr(bench, "methods", lambda *args, **kwargs: {"trees": Spy()})
    snr = 0.0
    assert bench.main(["--data", str(tiny_dataset), "--out", str(tmp_path), "--measured",
                       "--noise-on", "reference", "--snr", str(snr), "--methods", "trees",
                       "--split-by", "unit", "--no-operating-split"]) == 0
    assert sorted(seen) == list(range(len(measured)))  # every record, fit or scored
    loader = _stored(tiny_dataset, snr_db=snr, snr_on="reference", noise_seed=1)
    ratios = []
    for r, (x, ref) in seen.items():
        _, x_clean, ref_clean = clean._measured(r)
        _, x_train, ref_train = loader._measured(r)
        for bench_noise, train_noise in ((x - x_clean, x_train - x_clean),
                                         (ref - ref_clean, ref_train - ref_clean)):
            ratios.append(np.var(bench_noise) / np.var(train_noise))
    # the ratio of two noise powers of 2048 samples scatters by 4.4 %, the mean of 16 by 1.1 %
    assert np.all(np.abs(np.subtract(ratios, 1)) < 0.18) and abs(np.mean(ratios) - 1) < 0.05


def test_bad_options_are_refused(tiny_dataset, synthetic_dataset):
    from datasets.noise_floor import NoiseFloor

    plain = synthetic_dataset("plain.h5", [0, 1, 2], n_samples=256)
    with pytest.raises(ValueError, match="snr_on = 'both'"):
        IASDataset(tiny_dataset, snr_on="both")
    with pytest.raises(ValueError, match="snr_on = 'reference': .*plain.h5.* hold no "
                                         "references"):
        IASDataset(plain, snr_db=0.0, snr_on="reference")
    with pytest.raises(ValueError, match="measure = True: .*plain.h5 holds no generator"):
        IASDataset(plain, measure=True)
    with pytest.raises(ValueError, match="measure = 1"):
        IASDataset(tiny_dataset, measure=1)
    floor = NoiseFloor(np.array([[600.0, 20.0]]), np.array([1e-6]))
    with pytest.raises(ValueError, match="snr_on = 'reference' with a noise_floor"):
        IASDataset(tiny_dataset, snr_db=0.0, snr_on="reference", noise_floor=floor)


def test_items_carry_the_contribution_label_asked_for(tiny_dataset):
    with h5py.File(tiny_dataset, "r") as f:
        energy, coherence = f["labels/contributions"][:], f["labels/contributions_coherence"][:]
    assert not np.allclose(energy, coherence)  # two labels, not one
    for label, expected in (("energy", energy), ("coherence", coherence)):
        ds = IASDataset(tiny_dataset, contribution_label=label)
        np.testing.assert_array_equal(ds.labels()["contributions"], expected[ds.records])
        np.testing.assert_array_equal(ds[1]["contributions"].numpy(),
                                      expected[ds.records[1]].astype(np.float32))
    with pytest.raises(ValueError, match="contribution_label = 'power'"):
        IASDataset(tiny_dataset, contribution_label="power")


def test_a_file_measured_whole_is_cached_beside_it_keyed_by_its_bytes_and_encoder(
        tiny_dataset, tmp_path, monkeypatch):
    import copy
    import shutil

    from datasets.measurement import cache_folder, measure_file
    from datasets.store import load_arrays

    path = tmp_path / "d.h5"
    shutil.copy(tiny_dataset, path)
    true = load_arrays(path, references=True)
    expected = dict(true)
    assert measure_file(expected, path, cache=False) == "measured"
    assert not cache_folder(path).exists()
    calls = []
    measure = FileEncoder.measure

    def counted(self, *args, **kwargs):
        calls.append(args[1:])
        return measure(self, *args, **kwargs)
    monkeypatch.setattr(FileEncoder, "measure", counted)

    def measured(**kwargs):
        calls.clear()
        data = dict(true)
        return data, measure_file(data, path, **kwargs), len(calls)

    first, source, n = measured()
    assert source.startswith("measured, cached in ") and n == 2 * len(true["index"])
    entries = list(cache_folder(path).glob("*.npz"))
    assert len(entries) == 1 and source.endswith(str(entries[0]))
    second, source, n = measured()  # read back: the encoder is not run
    assert source == f"read {entries[0]}" and n == 0
    for data in (first, second):
        for key in ("signals", "references"):
            np.testing.assert_array_equal(data[key], expected[key])
            assert not np.array_equal(data[key], true[key])

    config = copy.deepcopy(stored_config(path))  # another encoder setting misses
    config.dataset.encoder["jitter_rms"] *= 2
    other, source, n = measured(encoder=FileEncoder(config))
    assert source.startswith("measured, cached") and n == 2 * len(true["index"])
    assert not np.array_equal(other["signals"], expected["signals"])
    assert list(cache_folder(path).glob("*.npz")) != entries  # the new entry replaced it
    assert len(list(cache_folder(path).glob("*.npz"))) == 1

    measured()  # the file's own encoder again, cached again
    with h5py.File(path, "r+") as f:  # a changed file misses
        f["signals"][2, 100] += 1e-3
    changed, source, n = measured()
    assert source.startswith("measured, cached") and n == 2 * len(true["index"])

    with pytest.raises(ValueError, match="every row of the file, in order"):
        measure_file(load_arrays(path, rows=[1, 0]), path)


def test_a_loader_reads_its_records_from_the_files_measurement_cache_alike(
        tiny_dataset, tmp_path, monkeypatch):
    import shutil

    from datasets import measured_store
    from datasets.measurement import measure_file
    from datasets.store import load_arrays

    path = tmp_path / "d.h5"
    shutil.copy(tiny_dataset, path)
    measured_store.forget()
    from datasets.healthy_reference import StoredReference

    spec = {"nfft": 8192, "bins": 64, "floor_db": -60.0}
    kwargs = dict(measure=True, cache_measured=True, record_spectrum=spec, snr_db=0.0,
                  healthy_reference=StoredReference(spec, False, 1024).to_dict())
    measuring = IASDataset(path, **kwargs)
    expected = [measuring[i] for i in range(len(measuring))]
    measure_file(load_arrays(path, references=True), path)  # the cache entry, as diagnosis
    measured_store.forget()

    def refused(self, *args, **kwargs):
        raise AssertionError("the encoder ran although the file's cache holds the record")
    monkeypatch.setattr(FileEncoder, "measure", refused)
    reading = IASDataset(path, **kwargs)
    for i, item in enumerate(expected):  # the same items, bit for bit, without the encoder
        got = reading[i]
        for key in ("signal", "record_spectrum"):
            np.testing.assert_array_equal(got[key].numpy(), item[key].numpy())
    # another loader of the process shares the arrays read
    again = IASDataset(path, **kwargs)
    clean = again.read_record(0)
    assert again._encoded(0, clean, again.table.encoder_seed) is not None
    assert measured_store.cached_measured(path, again._encoders[0], "signals") is \
        measured_store.cached_measured(path, reading._encoders[0], "signals")
    with pytest.raises(ValueError, match="name = 'labels'"):
        measured_store.cached_measured(path, again._encoders[0], "labels")
    # a file changed while the process runs is looked up again: its old entry no longer
    # matches it, so nothing is served from memory
    import os

    for loader in (measuring, reading, again):
        loader.close()
    with h5py.File(path, "r+") as f:
        f["signals"][0, 100] += 1e-3
    os.utime(path, ns=(1, 2))  # another modification time, whatever the clock's grain
    assert measured_store.cached_measured(path, again._encoders[0], "signals") is None
    measured_store.forget()


def test_the_measured_store_command_makes_the_entry_a_loader_then_reads(
        tiny_dataset, tmp_path, capsys):
    import shutil

    from datasets import measured_store
    from datasets.measurement import cache_folder

    path = tmp_path / "d.h5"
    shutil.copy(tiny_dataset, path)
    assert measured_store.main([str(path)]) == 0
    assert "measured, cached in" in capsys.readouterr().out
    assert len(list(cache_folder(path).glob("*.npz"))) == 1
    summary = tmp_path / "out" / "measured.json"
    # made already: read, not measured again
    assert measured_store.main([str(path), "--summary", str(summary)]) == 0
    assert capsys.readouterr().out.startswith(f"{path}: read ")
    import json

    assert json.loads(summary.read_text())[str(path)].startswith("read ")
    measured_store.forget()
    encoder = FileEncoder.of_file(path)
    stored = measured_store.cached_measured(path, encoder, "signals")
    served = IASDataset(path, measure=True).measured(3)[1]
    np.testing.assert_array_equal(stored[3], served)
    with pytest.raises(SystemExit) as stop:
        measured_store.main([str(tmp_path / "none.h5")])
    assert stop.value.code == 2 and "none.h5: no such file" in capsys.readouterr().err
    measured_store.forget()
