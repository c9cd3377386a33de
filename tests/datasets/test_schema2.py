"""Schema 2: everything off gives the schema-1 records; units, seeds and references; the
labels; bad input refused first; schema-1.1 files read or refused clearly."""

from __future__ import annotations

import json
import shutil
from dataclasses import asdict, replace
from pathlib import Path

import h5py
import numpy as np
import pytest
from hydra import compose, initialize_config_dir

import sim
from datasets import units as units_module
from datasets.generate import EXIT_CONFIG, generate, run
from datasets.healthy_reference import stored_config
from datasets.labels import SEVERITY_FIELDS
from datasets.sampling import draw_record
from datasets.schema import load_config
from datasets.splits import read_table, split_records
from datasets.store import SCHEMA_VERSION, StoreError, load_arrays
from sim import ParameterError
from tests.rounding import SPEED_ULPS, assert_within_rounding

ROOT = Path(__file__).resolve().parents[2]
CONFIG_DIR = ROOT / "configs"
GOLDEN = ROOT / "tests" / "data" / "schema1_dataset_golden.npz"
# A handful of short records on 3 units, with the realistic effects and the reference.
SMALL = ["dataset=small", "dataset.n_records=5", "dataset.seed=5", "dataset.units=3",
         "signal.duration=0.2", "signal.settle_time=0.2", "dataset.coherence_nperseg=256",
         "executor.progress=false"]


def compose_generate(*overrides):
    """The config of these overrides, on schema 2.0's dataset config
    (``dataset=archive/schema2_0``, whose tolerances these tests read) unless they name
    another (schema 2.1's additions: tests/datasets/test_schema2_1.py)."""
    if not any(o.startswith("dataset=") for o in overrides):
        overrides = ("dataset=archive/schema2_0", *overrides)
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        return compose(config_name="generate", overrides=list(overrides))


def config(*overrides):
    return load_config(compose_generate(*overrides))


# --- everything off: the schema-1 records -------------------------------------------------

@pytest.fixture(scope="module")
def schema1_file(tmp_path_factory):
    """The golden config, with the archived everything-off dataset config in place of
    dataset=small (the same records: only name and n_records differ, both overridden)."""
    golden = np.load(GOLDEN)
    overrides = [o for o in golden["overrides"].tolist()
                 if o != "dataset=small" and not o.startswith("dataset.output")]
    out = tmp_path_factory.mktemp("schema1") / "g.h5"
    summary = generate(config("dataset=archive/schema1", *overrides, f"dataset.output={out}"))
    assert summary.written == 4 and not summary.failures
    return out


def test_everything_off_gives_the_schema1_records(schema1_file):
    """The golden file's records, made on another CPU: the float32 samples and shares to
    one ULP of their storage, which a rounding-level difference of the float64 record
    (:mod:`tests.rounding`) can flip; the draws and labels bit for bit."""
    golden = np.load(GOLDEN)
    with h5py.File(schema1_file, "r") as f:
        assert f.attrs["schema_version"] == SCHEMA_VERSION
        assert_within_rounding(f["signals"][:], golden["signals"],
                               golden["nominal_speed"][:, None], SPEED_ULPS, "signals")
        np.testing.assert_array_equal(f["records/nominal_speed"][:], golden["nominal_speed"])
        np.testing.assert_array_equal(f["operating/input_speed_rpm"][:], golden["operating_rpm"])
        np.testing.assert_array_equal(f["operating/load_torque"][:], golden["operating_torque"])
        for name in ("kinds", "planet", *SEVERITY_FIELDS):
            np.testing.assert_array_equal(f[f"labels/{name}"][:], golden[name], err_msg=name)
        assert_within_rounding(f["labels/contributions_coherence"][:], golden["contributions"],
                               0.0, 0, "contributions")
        assert "references" not in f
        assert np.all(f["records/unit"][:] == -1)
        cases = [sim.Case.from_dict(json.loads(c)) for c in f["records/case"][:]]
    for case in cases:  # the nominal gearbox, every effect off
        assert case.gearbox == sim.Gearbox() and not case.effects.any


def test_the_new_draws_leave_the_schema1_draws_alone(tmp_path):
    """Units, effects and reference seeds come from sub-streams: a record's condition and
    faults are the same whatever is switched on."""
    out = f"dataset.output={tmp_path}/d.h5"
    on = config("dataset.units=7", out)
    off = config("dataset=archive/schema1", out)
    for i in range(200):
        a, b = draw_record(on, i), draw_record(off, i)
        assert (a.operating, a.faults) == (b.operating, b.faults)
        assert b.unit == -1 and 0 <= a.unit < 7
        assert (a.effects_seed, a.reference_seed, a.encoder_seed, a.reference_encoder_seed) \
            == (b.effects_seed, b.reference_seed, b.encoder_seed, b.reference_encoder_seed)
        assert len({a.effects_seed, a.reference_seed, a.encoder_seed,
                    a.reference_encoder_seed}) == 4
        assert all(0 <= s < 2 ** 63 for s in (a.effects_seed, a.reference_seed))


# --- units --------------------------------------------------------------------------------

def _relative(section, name):
    return next(group for group, params in units_module.RELATIVE.items()
                if (section, name) in params)


def test_a_unit_is_one_gearbox_drawn_within_its_tolerances(tmp_path):
    cfg = config("dataset.units=6", f"dataset.output={tmp_path}/d.h5")
    tol = cfg.dataset.tolerances
    nominal = cfg.base_case()
    drawn = {u: units_module.unit_parameters(cfg, u) for u in range(6)}
    assert len({g for g, _ in drawn.values()}) == 6  # six distinct units
    for i in range(60):  # a unit is the same gearbox in every record that has it
        spec = draw_record(cfg, i)
        case = spec.case(cfg)
        assert (case.gearbox, case.bearing) == drawn[spec.unit]
        assert case.effects.seed == spec.effects_seed
        assert spec.reference_case(cfg).effects.seed == spec.reference_seed
        assert spec.reference_case(cfg).faults == ()
    for gearbox, bearing in drawn.values():
        for group, params in units_module.RELATIVE.items():
            spread = getattr(tol, group)
            for section, name in params:
                value = getattr(gearbox if section == "gearbox" else bearing, name)
                base = getattr(getattr(nominal, section), name)
                assert abs(value / base - 1) <= spread, name
                assert value != base, name  # every spread of the defaults is > 0
        n = gearbox.n_planets
        for name in ("pin_error_radial", "pin_error_tangential"):
            values = np.array(getattr(gearbox, name))
            assert values.shape == (n,) and np.all(np.abs(values) <= getattr(tol, name))
        assert 0 < gearbox.eccentricity_sun <= tol.eccentricity_sun
        assert 0 < gearbox.eccentricity_ring <= tol.eccentricity_ring
        assert len(gearbox.eccentricity_planets) == n
        assert all(0 < e <= tol.eccentricity_planet for e in gearbox.eccentricity_planets)
        assert all(0 <= p < 360 for p in gearbox.eccentricity_planet_phases_deg)
        # what the draw leaves alone
        assert (gearbox.z_sun, gearbox.module, gearbox.inertia_motor) \
            == (nominal.gearbox.z_sun, nominal.gearbox.module, nominal.gearbox.inertia_motor)
        assert bearing.n_balls == nominal.bearing.n_balls


def test_one_tolerance_changes_its_parameters_only(tmp_path):
    out = f"dataset.output={tmp_path}/d.h5"
    a = config("dataset.units=4", out)
    b = config("dataset.units=4", "dataset.tolerances.mass=0.05", out)
    zero = config("dataset.units=4", "dataset.tolerances.mass=0", out)
    nominal = a.base_case()
    for u in range(4):
        (ga, ba), (gb, bb), (gz, bz) = (units_module.unit_parameters(c, u) for c in (a, b, zero))
        mass = {name for _, name in units_module.RELATIVE["mass"]}
        for obj_a, obj_b, obj_z, base in ((ga, gb, gz, nominal.gearbox),
                                          (ba, bb, bz, nominal.bearing)):
            for field, value in asdict(obj_a).items():
                if field in mass:
                    # the same draw, scaled by the spread; zero keeps the nominal exactly
                    da = value / getattr(base, field) - 1
                    db = getattr(obj_b, field) / getattr(base, field) - 1
                    assert db == pytest.approx(da * 0.05 / 0.02, rel=1e-9)
                    assert getattr(obj_z, field) == getattr(base, field)
                else:
                    assert getattr(obj_b, field) == value == getattr(obj_z, field), field


def test_units_zero_is_the_nominal_gearbox(tmp_path):
    cfg = config("dataset.units=0", f"dataset.output={tmp_path}/d.h5")
    base = cfg.base_case()
    assert units_module.unit_parameters(cfg, -1) == (base.gearbox, base.bearing)
    with pytest.raises(ValueError, match="unit = 0"):
        units_module.unit_parameters(cfg, 0)
    spec = draw_record(cfg, 3)
    assert spec.unit == -1 and spec.case(cfg).gearbox == base.gearbox
    # without tolerances every unit is the nominal gearbox too
    flat = config("dataset.units=3", *(f"dataset.tolerances.{k}=0" for k in (
        *cfg.dataset.tolerances.RELATIVE_FIELDS, *cfg.dataset.tolerances.ABSOLUTE_FIELDS)),
        f"dataset.output={tmp_path}/d.h5")
    assert units_module.unit_parameters(flat, 2) == (base.gearbox, base.bearing)


def test_a_units_encoder_has_line_errors_of_its_own(tmp_path):
    cfg = config("dataset.units=3", f"dataset.output={tmp_path}/d.h5")
    errors = [units_module.unit_line_errors(cfg, u) for u in (-1, 0, 1, 1)]
    rms = np.radians(cfg.dataset.encoder["line_error_rms_deg"])
    for e in errors:
        assert e.shape == (cfg.dataset.encoder["lines"],)
        assert np.sqrt(np.mean(e ** 2)) == pytest.approx(rms)
    np.testing.assert_array_equal(errors[2], errors[3])
    assert not np.array_equal(errors[0], errors[1]) and not np.array_equal(errors[1], errors[2])
    assert units_module.unit_line_errors(config("dataset.encoder=null",
                                                f"dataset.output={tmp_path}/d.h5"), 0) is None


# --- generated records: executors, labels, references -------------------------------------

def _read(path):
    with h5py.File(path, "r") as f:
        out = {}
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()])
                     if isinstance(obj, h5py.Dataset) else None)
    for key in ("records/seconds", "records/simulations"):  # bookkeeping
        out.pop(key)
    return out


@pytest.fixture(scope="module")
def serial_file(tmp_path_factory):
    """The records one at a time (each record's runs still batched together)."""
    out = tmp_path_factory.mktemp("serial") / "d.h5"
    summary = generate(config(*SMALL, "executor=serial", "executor.batch=1",
                              f"dataset.output={out}"))
    assert summary.written == 5 and not summary.failures
    return out


def _assert_same(a, b):
    assert set(a) == set(b)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def test_units_and_records_are_the_same_on_a_local_pool(serial_file, tmp_path):
    summary = generate(config(*SMALL, "executor=local", "executor.workers=2",
                              f"dataset.output={tmp_path}/d.h5"))
    _assert_same(_read(summary.output), _read(serial_file))


def test_records_do_not_depend_on_how_many_are_batched_together(serial_file, tmp_path):
    for batch in (2, 5):
        summary = generate(config(*SMALL, "executor=serial", f"executor.batch={batch}",
                                  f"dataset.output={tmp_path}/b{batch}.h5"))
        _assert_same(_read(summary.output), _read(serial_file))


def test_units_and_records_are_the_same_on_dask(serial_file, tmp_path):
    pytest.importorskip("dask.distributed")
    summary = generate(config(*SMALL, "executor=dask_local", "executor.workers=2",
                              f"dataset.output={tmp_path}/d.h5"))
    _assert_same(_read(summary.output), _read(serial_file))


def test_stored_records_hold_their_unit_seeds_and_labels(serial_file):
    stored = stored_config(serial_file)
    with h5py.File(serial_file, "r") as f:
        cases = [sim.Case.from_dict(json.loads(c)) for c in f["records/case"][:]]
        unit = f["records/unit"][:]
        kinds = f["labels/kinds"][:]
        shares, coherence = f["labels/contributions"][:], f["labels/contributions_coherence"][:]
        interaction = f["labels/interaction"][:]
        simulations = f["records/simulations"][:]
        refs, signals = f["references"][:], f["signals"][:]
        seeds = {k: f[f"records/{k}"][:] for k in ("effects_seed", "reference_seed",
                                                   "encoder_seed", "reference_encoder_seed")}
        assert f.attrs["unit_family"] == units_module.unit_family(stored.resolved)
    assert set(unit.tolist()) == {0, 1, 2}
    for row, case in enumerate(cases):
        spec = draw_record(stored, row)
        assert case == spec.case(stored)  # every drawn value is in the case JSON
        assert (case.gearbox, case.bearing) == units_module.unit_parameters(stored, unit[row])
        for key, values in seeds.items():
            assert values[row] == getattr(spec, key)
        m = int(kinds[row].sum())
        present = kinds[row] == 1
        assert np.all(shares[row][~present] == 0) and np.all(coherence[row][~present] == 0)
        if m == 0:
            assert interaction[row] == 0 and not shares[row].any()
        elif m == 1:
            assert interaction[row] == 0
            assert shares[row][present].tolist() == coherence[row][present].tolist() == [1.0]
        else:
            assert shares[row].sum() == pytest.approx(1, abs=1e-6)
            assert coherence[row].sum() == pytest.approx(1, abs=1e-6)
            assert 0 < interaction[row] < np.inf
        # compound, m alone and the twin for m >= 2; and the reference (random effects)
        assert simulations[row] == 1 + (m + 1 if m >= 2 else 0) + 1
        if m == 0:  # its reference is the same gearbox at the same condition: another run
            assert not np.array_equal(refs[row], signals[row])
    assert {int(k.sum()) for k in kinds} >= {0, 1, 2}, "the fixture should hold every case"


def test_the_reference_is_the_units_healthy_gearbox_with_its_own_seed(serial_file):
    with h5py.File(serial_file, "r") as f:
        cases = [sim.Case.from_dict(json.loads(c)) for c in f["records/case"][:]]
        seeds = f["records/reference_seed"][:]
        ref = f["references"][0].astype(np.float64) + f["records/nominal_speed"][0]
    ratios = []
    for row, case in enumerate(cases):
        healthy = replace(case, faults=(), effects=replace(case.effects, seed=int(seeds[row])))
        again = sim.simulate(healthy).carrier_ias
        if row == 0:
            np.testing.assert_allclose(ref, again, rtol=0, atol=1e-9)  # float32 rounding
        twin = sim.simulate(replace(healthy, effects=case.effects)).carrier_ias
        ratios.append(np.var(twin - again) / ((np.var(twin) + np.var(again)) / 2))
    # Independent randomness: the healthy gearbox with the record's random draws and with
    # the reference's differ by about as much as each fluctuates (independent runs of one
    # random drive: twice; these 0.2 s records hold few cycles of the 1-5 Hz noises, 1.1 on
    # average, 0.25 to 1.95). Had the reference reused the record's speed-control noise,
    # 0.15; its speed and load noise, 0.0006, which a difference > 1e-6 rad/s let pass.
    assert np.mean(ratios) > 0.5, ratios


def test_split_by_unit_on_a_generated_file(serial_file):
    table = read_table(serial_file)
    splits = split_records(serial_file, (0.5, 0.25, 0.25), seed=0, by="unit")
    sides = [set(table.unit[ids].tolist()) for ids in splits.values()]
    assert sum(len(s) for s in sides) == len(set().union(*sides))


# --- bad input ----------------------------------------------------------------------------

@pytest.mark.parametrize(("override", "field"), [
    ("dataset.tolerances.mesh_stiffness=-0.01", "dataset.tolerances.mesh_stiffness"),
    ("dataset.tolerances.damping_ratio=1.0", "dataset.tolerances.damping_ratio"),
    ("dataset.tolerances.clearance=-0.2", "dataset.tolerances.clearance"),
    ("dataset.tolerances.pin_error_radial=-1e-6", "dataset.tolerances.pin_error_radial"),
    ("dataset.tolerances.eccentricity_ring=1e-3", "dataset.tolerances.eccentricity_ring"),
    ("dataset.units=-1", "dataset.units"),
    ("dataset.encoder.lines=0", "dataset.encoder.lines"),
    ("dataset.encoder.clock_hz=3e4", "dataset.encoder.clock_hz"),  # 6.4 kHz of pulses
    ("+dataset.encoder.disc=glass", "dataset.encoder"),
    ("dataset.encoder.output=counts", "dataset.encoder.output"),
    ("effects.seed=7", "effects.seed"),
    ("effects.slip_rms=0.5", "effects.slip_rms"),
    ("effects.slip_bandwidth=1000", "effects.slip_bandwidth"),  # above fs / 8
])
def test_bad_input_is_refused_before_any_simulation(override, field, tmp_path, capsys,
                                                    monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("simulated before the config was checked")

    monkeypatch.setattr(sim, "simulate", never)
    out = tmp_path / "sub" / "d.h5"
    cfg = compose_generate(f"dataset.output={out}", override)
    with pytest.raises(ParameterError, match=field.replace(".", r"\.")):
        load_config(cfg)
    assert run(cfg) == EXIT_CONFIG
    err = capsys.readouterr().err
    assert field in err and "accepted" in err
    assert not (tmp_path / "sub").exists()


def test_the_clock_is_checked_at_the_fastest_condition(tmp_path):
    """64.5 kHz is needed at 1200 rpm; a 1.7-fold slower top speed passes at 40 kHz."""
    out = f"dataset.output={tmp_path}/d.h5"
    with pytest.raises(ParameterError, match="1200 rpm"):
        config("dataset.encoder.clock_hz=4e4", out)
    config("dataset.encoder.clock_hz=4e4", "operating.input_speed_rpm=[600,700]", out)


# --- schema-1.1 files ---------------------------------------------------------------------

def _as_schema1(source: Path, dest: Path) -> Path:
    """A schema-1.1 file of the same records: the layout schema 1.1 wrote."""
    shutil.copy(source, dest)
    with h5py.File(dest, "r+") as f:
        for name in ("labels/interaction", "labels/contributions_coherence", "records/unit",
                     "records/effects_seed", "records/reference_seed", "records/encoder_seed",
                     "records/reference_encoder_seed", "references"):
            if name in f:
                del f[name]
        f.attrs["schema_version"] = "1.1"
        del f.attrs["unit_family"]
    return dest


def test_a_schema1_file_is_read_with_what_it_has(schema1_file, serial_file, tmp_path):
    old = _as_schema1(schema1_file, tmp_path / "old.h5")
    data = load_arrays(old)
    golden = np.load(GOLDEN)
    assert data["schema_version"] == "1.1"
    # its contributions are its coherence label, the only one it has
    np.testing.assert_array_equal(data["contributions"], data["contributions_coherence"])
    assert np.all(data["unit"] == -1) and np.all(np.isnan(data["interaction"]))
    np.testing.assert_array_equal(data["kinds"], golden["kinds"])
    with pytest.raises(StoreError, match="holds no references"):
        load_arrays(old, references=True)
    table = read_table(old)
    assert table.schema_version == "1.1" and np.all(table.unit == -1)
    assert_splits = split_records(old, (0.5, 0.25, 0.25), by="unit")
    assert sum(ids.size for ids in assert_splits.values()) == 4
    with pytest.raises(ValueError, match="schema version"):
        read_table([old, serial_file])  # their contribution labels differ


def test_reuse_refuses_a_schema1_file_and_another_version_is_refused(schema1_file,
                                                                     tmp_path):
    old = _as_schema1(schema1_file, tmp_path / "old.h5")
    golden = np.load(GOLDEN)
    overrides = [o for o in golden["overrides"].tolist()
                 if o != "dataset=small" and not o.startswith("dataset.output")]
    cfg = config("dataset=archive/schema1", *overrides, "dataset.n_records=5",
                 f"dataset.output={tmp_path}/new.h5", f"dataset.reuse=[{old}]")
    with pytest.raises(StoreError, match=r"dataset.reuse: .*old.h5 is a schema-1.1 file.*"
                                         "regenerate"):
        generate(cfg)
    assert not (tmp_path / "new.h5").exists() and not (tmp_path / "new.h5.parts").exists()
    with h5py.File(old, "r+") as f:
        f.attrs["schema_version"] = "0.9"
    for reader in (load_arrays, read_table):
        with pytest.raises((StoreError, ValueError),
                           match=r"old.h5 has schema_version '0.9', expected '2.1'.*"
                                 "regenerate"):
            reader(old)


def test_the_default_config_makes_schema2_records():
    """The default generator: realistic effects, 50 units, a reference, an encoder."""
    cfg = compose_generate()
    assert cfg.dataset.units > 0 and cfg.dataset.reference and cfg.dataset.encoder.lines > 0
    assert cfg.effects.slip_rms > 0
