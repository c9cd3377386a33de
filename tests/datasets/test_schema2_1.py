"""Schema 2.1's datasets: schema 2.0's records kept under ``dataset=archive/schema2_0``,
the new defaults reaching the records, files of 2.0 still read.

Reference: ``tests/data/schema2_0_dataset_golden.npz``, five records of schema 2.0's
generator (commit 53107e1, ``dataset=small`` as it was then, 3 units, the realistic
effects, the healthy reference), made on another CPU (:mod:`tests.rounding`).
"""

import json
from pathlib import Path

import h5py
import numpy as np
import pytest
from hydra import compose, initialize_config_dir

import sim
from datasets.generate import generate
from datasets.schema import load_config
from datasets.store import READABLE_VERSIONS, SCHEMA_VERSION, load_arrays
from tests.rounding import SPEED_ULPS, assert_within_rounding

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = np.load(ROOT / "tests" / "data" / "schema2_0_dataset_golden.npz")


def config(*overrides):
    with initialize_config_dir(config_dir=str(ROOT / "configs"), version_base="1.3"):
        return load_config(compose(config_name="generate", overrides=list(overrides)))


def golden_overrides(dataset: str, out) -> list[str]:
    """The golden's overrides with ``dataset`` for its ``dataset=small``."""
    return [dataset if o == "dataset=small" else o
            for o in GOLDEN["overrides"].tolist()] + [f"dataset.output={out}"]


@pytest.fixture(scope="module")
def schema2_0_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("schema2_0") / "g.h5"
    summary = generate(config(*golden_overrides("dataset=archive/schema2_0", out)))
    assert summary.written == 5 and not summary.failures
    return out


def test_the_archived_config_gives_schema_2_0_s_records(schema2_0_file):
    """Signals and references to one ULP of their float32 storage (made on another CPU),
    every draw and label as stored; the config's fingerprint is schema 2.0's."""
    with h5py.File(schema2_0_file, "r") as f:
        assert f.attrs["schema_version"] == SCHEMA_VERSION == "2.1"
        assert f.attrs["fingerprint"] == GOLDEN["fingerprint"]
        scale = GOLDEN["records/nominal_speed"][:, None]
        for name in ("signals", "references"):
            assert_within_rounding(f[name][:], GOLDEN[name], scale, SPEED_ULPS, name)
        for key in GOLDEN.files:
            if key.startswith(("labels/", "records/", "operating/")) \
                    and key != "records/simulations":
                stored = GOLDEN[key]
                if key.startswith("labels/contributions") or key == "labels/interaction":
                    # Shares of float32 signals: to their storage's last place.
                    np.testing.assert_allclose(f[key][:], stored, rtol=0, atol=1e-6,
                                               err_msg=key)
                else:
                    np.testing.assert_array_equal(f[key][:], stored, err_msg=key)


def test_schema_2_1_s_defaults_reach_the_records(tmp_path):
    """The default config is schema 2.1's: the effects that hold together, the ISO grade,
    the per-unit and per-planet spreads; its fingerprint differs from schema 2.0's."""
    cfg = config(*golden_overrides("dataset=small", tmp_path / "d.h5"))
    fx = cfg.base_case().effects
    assert fx.fault_streams == "identity" and fx.shaft_kinematics and fx.ball_spin_slip \
        and fx.start_phases
    assert cfg.dataset.tolerances.grade == "iso_standard"
    assert cfg.fingerprint() != str(GOLDEN["fingerprint"])
    summary = generate(cfg)
    assert summary.written == 5 and not summary.failures
    with h5py.File(summary.output, "r") as f:
        cases = [sim.Case.from_dict(json.loads(c)) for c in f["records/case"][:]]
        signals = f["signals"][:]
    assert not np.allclose(signals, GOLDEN["signals"])
    for case in cases:
        assert case.effects.start_phases and case.effects.shaft_kinematics
        assert len(case.gearbox.bearing_clearances) == case.gearbox.n_planets
        assert len(set(case.gearbox.bearing_contact_stiffnesses)) == case.gearbox.n_planets


def test_a_schema_2_0_file_still_loads(schema2_0_file, tmp_path):
    """A 2.0 file's layout is 2.1's: it loads whole, with its units and labels."""
    old = tmp_path / "old.h5"
    old.write_bytes(schema2_0_file.read_bytes())
    with h5py.File(old, "a") as f:
        f.attrs["schema_version"] = "2.0"
    assert READABLE_VERSIONS == ("2.1", "2.0", "1.1")
    arrays = load_arrays(old, references=True)
    assert arrays["schema_version"] == "2.0"
    np.testing.assert_array_equal(arrays["unit"], GOLDEN["records/unit"])
    np.testing.assert_array_equal(arrays["contributions_coherence"],
                                  load_arrays(schema2_0_file)["contributions_coherence"])


def test_a_record_s_labels_are_those_recomputed_from_its_faults_run_alone(tmp_path):
    """A compound of a ball waviness behind a race waviness (schema 2.0's label bug):
    its energy shares and interaction, as the generator stores them, equal those
    recomputed here from the compound, each of its faults simulated alone (the fault as
    the case holds it, keyed on its identity) and its healthy twin."""
    from datasets.sampling import draw_record
    from datasets.worker import clear_caches, simulate_record
    from sim.analysis import fault_energy_shares

    cfg = config("dataset=small", "signal.duration=0.2", "signal.settle_time=0.2",
                 "dataset.reference=false", f"dataset.output={tmp_path / 'd.h5'}")
    index = next(i for i in range(500)
                 if {f.kind for f in draw_record(cfg, i).faults}
                 >= {"distributed_ball", "distributed_inner"}
                 or {f.kind for f in draw_record(cfg, i).faults}
                 >= {"distributed_ball", "distributed_outer"})
    case = draw_record(cfg, index).case(cfg)
    kinds = [f.kind for f in case.faults]
    assert kinds.index("distributed_ball") > 0  # behind a race waviness in the list
    clear_caches()
    record = simulate_record(cfg.resolved, index)
    compound = sim.simulate(case).carrier_ias
    singles = [sim.simulate(case.with_faults(f)).carrier_ias for f in case.faults]
    healthy = sim.simulate(case.with_faults()).carrier_ias
    shares, interaction = fault_energy_shares(compound, singles, healthy)
    for kind, share in zip(kinds, shares, strict=True):
        assert record["labels"]["contributions"][sim.FAULT_KINDS.index(kind)] \
            == np.float32(share), kind
    assert record["labels"]["interaction"] == np.float32(interaction)
    # ... and each single is the compound's fault: the ball waviness's per-ball phases and
    # amplitudes alone are those it has in the compound (under schema 2.0's key, not).
    from sim.assembly import build_model

    ball = kinds.index("distributed_ball")
    in_compound = build_model(case).effects.fault_ball[ball]
    alone = build_model(case.with_faults(case.faults[ball])).effects.fault_ball[0]
    assert not np.allclose(in_compound, [1.0, 0.0])
    np.testing.assert_array_equal(alone, in_compound)
