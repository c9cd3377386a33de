"""Manufacturing tolerance grades (dataset.tolerances.grade) and the spreads added after
schema 2.0: the grades' values are the standards' formulas and tables; a config without a
grade draws schema 2.0's units bit for bit and keeps its fingerprint; a grade's units lie
within its bounds; bad input is refused first, naming the field."""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

import sim
from datasets import units as units_module
from datasets.generate import EXIT_CONFIG, run
from datasets.schema import ToleranceSpace, fingerprint_of, load_config, without_added_fields
from datasets.tolerance_grades import GRADES, grade_values
from sim import ParameterError

CONFIG_DIR = Path(__file__).resolve().parents[2] / "configs"


def compose_generate(*overrides):
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        return compose(config_name="generate", overrides=list(overrides))


@pytest.fixture
def config(tmp_path):
    def make(*overrides):
        return load_config(compose_generate(f"dataset.output={tmp_path}/d.h5", *overrides))
    return make


def grade(name):
    return f"dataset.tolerances.grade={name}"


SCHEMA2_0 = "dataset=archive/schema2_0"
"""Schema 2.0's dataset config, as configs/dataset/default.yaml was before schema 2.1."""


# --- the grades' values, from the standards ------------------------------------------------

def test_the_iso_grades_are_the_standards_formulas_and_tables():
    """Each value evaluated here from the standard, independently of datasets.tolerance_grades."""
    gearbox = sim.Gearbox()
    m = gearbox.module * 1e3  # 5 mm
    # ISO 286-1: IT = k i, i = 0.45 D^(1/3) + 0.001 D [um], D the geometric mean of the
    # size range [mm]; k = 7 for IT5, 10 for IT6; Table 1 rounds it. The pins' size is the
    # carrier radius, m (z_s + z_p) / 2 = 135 mm, in the range over 120 up to 180 mm.
    radius = 0.5 * m * (gearbox.z_sun + gearbox.z_planet)
    assert radius == 135.0 and 120 < radius <= 180
    size = math.sqrt(120 * 180)
    i = 0.45 * size ** (1 / 3) + 0.001 * size
    table = {5: 18, 6: 25}  # ISO 286-1, Table 1, over 120 up to 180 mm
    for it, k in ((5, 7), (6, 10)):
        assert round(k * i) == table[it]
    # ISO 1328-2 Annex B: F_r = 0.24 m_n + sqrt(d) + 5.6 um in class 5, sqrt(2) a class;
    # an eccentricity e alone gives a runout of 2 e.
    def runout(z, quality):
        return (0.24 * m + math.sqrt(m * z) + 5.6) * 2 ** ((quality - 5) / 2) * 1e-6
    for name, it, quality in (("iso_fine", 5, 5), ("iso_standard", 6, 6)):
        values = grade_values(name, gearbox)
        assert values.pin_error == pytest.approx(0.5 * table[it] * 1e-6, rel=1e-12)
        for part, z in (("sun", 17), ("planet", 37), ("ring", 91)):
            assert getattr(values, f"eccentricity_{part}") == pytest.approx(
                0.5 * runout(z, quality), rel=1e-12), (name, part)
        # ISO 5753-1, Table 1, group N, bore over 24 up to 30 mm: diametral clearance
        # 5-20 um; the model's c is the radial gap, half of it.
        assert values.clearance_range == pytest.approx((2.5e-6, 10e-6), rel=1e-12)
        assert values.clearance_spread == 0.0
    # the sun at class 5: 1.2 + sqrt(85) + 5.6 = 16.02 um of runout, 8 um of eccentricity
    assert grade_values("iso_fine", gearbox).eccentricity_sun == pytest.approx(8.0098e-6,
                                                                               rel=1e-4)


def test_the_schema2_0_grade_is_schema_2_0s_default_config(config):
    values = grade_values("schema2_0", sim.Gearbox())
    tol = config(SCHEMA2_0).dataset.tolerances  # schema 2.0's configs/dataset/default.yaml
    assert values.pin_error == tol.pin_error_radial == tol.pin_error_tangential == 1e-6
    assert (values.eccentricity_sun, values.eccentricity_planet, values.eccentricity_ring) \
        == (tol.eccentricity_sun, tol.eccentricity_planet, tol.eccentricity_ring)
    assert values.clearance_spread == tol.clearance == 0.2 and values.clearance_range is None
    assert grade_values("custom", sim.Gearbox()) is None
    assert set(GRADES) == {"custom", "schema2_0", "iso_fine", "iso_standard"}
    a, b = (config(SCHEMA2_0, "dataset.units=20"),
            config(SCHEMA2_0, "dataset.units=20", grade("schema2_0")))
    for u in range(20):
        assert units_module.unit_parameters(a, u) == units_module.unit_parameters(b, u)


# --- schema 2.0's units and fingerprints, unchanged ----------------------------------------

# Computed BEFORE the grades and the added spreads existed (commit 53107e1,
# datasets/units.py of schema 2.0), from configs/dataset/default.yaml: every value a unit
# draws, as repr() gives it, so equal means bit for bit.
GOLDEN_UNITS = {
    0: {("gearbox", "mesh_stiffness_sun"): 517160633.5839803,
        ("gearbox", "mesh_stiffness_ring"): 477339047.95009506,
        ("gearbox", "support_stiffness_sun"): 10697504.562233733,
        ("gearbox", "support_stiffness_ring"): 969630457.4532443,
        ("gearbox", "support_stiffness_carrier"): 183490636.03567314,
        ("gearbox", "torsional_stiffness_ring"): 42267949.43897462,
        ("bearing", "contact_stiffness"): 11431555606.735601,
        ("gearbox", "mesh_damping_ratio"): 0.07515871034944224,
        ("gearbox", "support_damping_ratio"): 0.03283684343424039,
        ("gearbox", "shaft_damping_ratio"): 0.025021986033687278,
        ("bearing", "fit_damping_ratio"): 0.02889859912676654,
        ("bearing", "resonance_damping_ratio"): 0.0436645711833236,
        ("bearing", "clearance"): 4.881128971817021e-06,
        ("gearbox", "mass_sun"): 20.232542582949705,
        ("gearbox", "mass_planet"): 3.901473549907983,
        ("gearbox", "mass_ring"): 60.565056533583494,
        ("gearbox", "mass_carrier"): 57.47392966972961,
        ("bearing", "mass_inner_race"): 0.07927446346949936,
        ("bearing", "mass_outer_race"): 0.10122063046661067,
        ("gearbox", "inertia_sun"): 0.026522445160412293,
        ("gearbox", "inertia_planet"): 0.022494191610062372,
        ("gearbox", "inertia_ring"): 3.9020692622690274,
        ("gearbox", "inertia_carrier"): 0.7924224828391457,
        ("gearbox", "pin_error_radial"): (3.385971614473493e-08, 6.755603325080705e-07,
                                          1.6958999904266991e-07),
        ("gearbox", "pin_error_tangential"): (-9.275127015545756e-07, -4.4052334318745753e-07,
                                              -6.500274885970487e-07),
        ("gearbox", "eccentricity_sun"): 2.3375356660127643e-07,
        ("gearbox", "eccentricity_sun_phase_deg"): 191.61321089673828,
        ("gearbox", "eccentricity_planets"): (2.7790891445887344e-07, 4.992550389117294e-07,
                                              7.361087674849731e-07),
        ("gearbox", "eccentricity_planet_phases_deg"): (309.13722925567066, 271.4448612325028,
                                                        142.83335182865756),
        ("gearbox", "eccentricity_ring"): 7.850985451891205e-07,
        ("gearbox", "eccentricity_ring_phase_deg"): 16.996603295616378},
    7: {("gearbox", "mesh_stiffness_sun"): 511913155.48306125,
        ("gearbox", "mesh_stiffness_ring"): 501490205.65900815,
        ("bearing", "contact_stiffness"): 10504136421.538801,
        ("bearing", "clearance"): 4.887599277780436e-06,
        ("gearbox", "inertia_carrier"): 0.7664069800388521,
        ("gearbox", "pin_error_tangential"): (-9.61345369599994e-07, -2.4833822078115084e-07,
                                              -4.415761840133703e-08),
        ("gearbox", "eccentricity_planets"): (7.956292113463194e-07, 6.217539981414166e-07,
                                              1.680631355873863e-08),
        ("gearbox", "eccentricity_ring_phase_deg"): 346.06168858952145},
}

# sha256 (16 hex digits) of the repr of DRAWN over every unit of the config, computed
# BEFORE this change (commit 53107e1) with the function below.
# (configs/dataset/default.yaml then is archive/schema2_0 now.)
GOLDEN_DIGESTS = {"archive/schema2_0": "2b9c84777a964e0b",
                  "benchmark_schema2": "8b9c9be7eae75e6d"}
DRAWN = (
    *(("gearbox", n) for n in (
        "mesh_stiffness_sun", "mesh_stiffness_ring", "support_stiffness_sun",
        "support_stiffness_ring", "support_stiffness_carrier", "torsional_stiffness_ring",
        "mesh_damping_ratio", "support_damping_ratio", "shaft_damping_ratio", "mass_sun",
        "mass_planet", "mass_ring", "mass_carrier", "inertia_sun", "inertia_planet",
        "inertia_ring", "inertia_carrier", "pin_error_radial", "pin_error_tangential",
        "eccentricity_sun", "eccentricity_sun_phase_deg", "eccentricity_planets",
        "eccentricity_planet_phases_deg", "eccentricity_ring", "eccentricity_ring_phase_deg",
        "coupling_stiffness", "output_shaft_stiffness", "speed_control_bandwidth")),
    *(("bearing", n) for n in ("contact_stiffness", "clearance", "fit_damping_ratio",
                               "resonance_damping_ratio", "mass_inner_race", "mass_outer_race")))


def units_digest(cfg) -> str:
    h = hashlib.sha256()
    for u in range(cfg.dataset.units):
        gearbox, bearing = units_module.unit_parameters(cfg, u)
        for section, name in DRAWN:
            h.update(repr(getattr(gearbox if section == "gearbox" else bearing, name)).encode())
    return h.hexdigest()[:16]


def test_a_config_without_a_grade_draws_schema_2_0s_units_bit_for_bit(config):
    cfg = config(SCHEMA2_0)
    for u, golden in GOLDEN_UNITS.items():
        gearbox, bearing = units_module.unit_parameters(cfg, u)
        for (section, name), value in golden.items():
            assert getattr(gearbox if section == "gearbox" else bearing, name) == value, name
        assert gearbox.bearing_clearances == () and gearbox.bearing_contact_stiffnesses == ()
    for name, digest in GOLDEN_DIGESTS.items():
        assert units_digest(config(f"dataset={name}")) == digest, name


def test_the_added_spreads_at_zero_and_grade_custom_leave_the_units_alone(config):
    explicit = config(grade("custom"), *(f"dataset.tolerances.{k}=0"
                                         for k in ToleranceSpace.ADDED_FIELDS))
    assert units_digest(explicit) == GOLDEN_DIGESTS["archive/schema2_0"]


# Computed BEFORE this change (commit 53107e1, before any field of schema 2.1).
# (configs/dataset/default.yaml then is archive/schema2_0 now.)
GOLDEN_FINGERPRINTS = {"archive/schema2_0": ("27d30388859ba9a2", "b06c12b7f08c5b55"),
                       "benchmark": ("43a0e4efc090a5ac", "d99ccc962513cd2e"),
                       "benchmark_schema2": ("362a3c39c71b655d", "af1033ab52bb16da"),
                       "archive/schema1": ("14c3ef755d22558d", "6416b2411e1a4ec3")}


def test_todays_configs_keep_their_fingerprint_and_unit_family(config):
    for name, (fingerprint, family) in GOLDEN_FINGERPRINTS.items():
        cfg = config(f"dataset={name}")
        assert cfg.fingerprint() == fingerprint, name
        assert units_module.unit_family(cfg.resolved) == family, name
    # a config that writes the new fields at their schema-2.0 values hashes as one without
    cfg = config(SCHEMA2_0)
    written = config(SCHEMA2_0, grade("custom"))
    assert written.resolved["dataset"]["tolerances"]["grade"] == "custom"
    assert written.fingerprint() == cfg.fingerprint()
    assert units_module.unit_family(written.resolved) == units_module.unit_family(cfg.resolved)
    tolerances = {k: v for k, v in cfg.resolved["dataset"]["tolerances"].items()
                  if k not in ToleranceSpace.ADDED_FIELDS}
    before = {**cfg.resolved, "dataset": {**cfg.resolved["dataset"], "tolerances": tolerances}}
    assert fingerprint_of(before) == cfg.fingerprint()
    # another grade or a spread > 0 makes other units: another hash, another family
    for other in (config(SCHEMA2_0, grade("schema2_0")), config(SCHEMA2_0, grade("iso_fine")),
                  config(SCHEMA2_0, "dataset.tolerances.speed_loop=0.1")):
        assert other.fingerprint() != cfg.fingerprint()
        assert units_module.unit_family(other.resolved) \
            != units_module.unit_family(cfg.resolved)


def test_dropping_a_nested_added_field_copies_and_leaves_the_config_alone():
    resolved = {"dataset": {"tolerances": {"grade": "custom", "speed_loop": 0.0,
                                           "shaft_stiffness": 0.1, "mass": 0.02}},
                "effects": {"fault_streams": "identity"}}
    kept = {"dataset": {"tolerances": dict(resolved["dataset"]["tolerances"])},
            "effects": dict(resolved["effects"])}
    out = without_added_fields(resolved)
    assert out == {"dataset": {"tolerances": {"shaft_stiffness": 0.1, "mass": 0.02}},
                   "effects": {"fault_streams": "identity"}}
    assert resolved == kept
    assert without_added_fields({"dataset": {"units": 0}}) == {"dataset": {"units": 0}}


# --- a grade's units -----------------------------------------------------------------------

def test_a_grades_units_lie_within_its_bounds(config):
    n_units = 200
    fine = config(SCHEMA2_0, f"dataset.units={n_units}", grade("iso_fine"))
    standard = config(SCHEMA2_0, f"dataset.units={n_units}", grade("iso_standard"))
    nominal = fine.base_case()
    low, high = 2.5e-6, 10e-6
    clearances = []
    for u in range(n_units):
        gf, bf = units_module.unit_parameters(fine, u)
        gs, bs = units_module.unit_parameters(standard, u)
        for gearbox, bearing, values in ((gf, bf, grade_values("iso_fine", nominal.gearbox)),
                                         (gs, bs, grade_values("iso_standard",
                                                               nominal.gearbox))):
            for name in ("pin_error_radial", "pin_error_tangential"):
                assert np.all(np.abs(getattr(gearbox, name)) <= values.pin_error)
            assert 0 < gearbox.eccentricity_sun <= values.eccentricity_sun
            assert 0 < gearbox.eccentricity_ring <= values.eccentricity_ring
            assert all(0 < e <= values.eccentricity_planet for e in gearbox.eccentricity_planets)
            assert len(gearbox.bearing_clearances) == gearbox.n_planets
            assert all(low <= c <= high for c in gearbox.bearing_clearances)
            # the group replaces the relative clearance: the bearing's stays nominal
            assert bearing.clearance == nominal.bearing.clearance
            assert gearbox.bearing_contact_stiffnesses == ()
        # one stream, two scales: the grades draw the same numbers
        assert gs.pin_error_radial == pytest.approx(
            tuple(e * 12.5 / 9 for e in gf.pin_error_radial), rel=1e-9)
        assert gs.bearing_clearances == gf.bearing_clearances
        assert bs.contact_stiffness == bf.contact_stiffness  # the fields' spreads still act
        clearances.extend(gf.bearing_clearances)
    clearances = np.array(clearances)  # uniform over the group, not about the nominal 5 um
    assert clearances.min() < low + 0.05 * (high - low)
    assert clearances.max() > high - 0.05 * (high - low)
    assert abs(np.mean(clearances) - 0.5 * (low + high)) < 0.05 * (high - low)
    # the extreme units the generator validates reach the group's ends
    extremes = list(units_module.extreme_units(fine, nominal.gearbox, nominal.bearing))
    assert {g.bearing_clearances for g, _, _ in extremes} == {(low,) * 3, (high,) * 3}


def test_the_added_spreads_vary_what_they_name_and_nothing_else(config):
    spreads = {"shaft_stiffness": 0.2, "speed_loop": 0.1, "planet_clearance": 0.15,
               "planet_contact_stiffness": 0.05}
    base = config(SCHEMA2_0, "dataset.units=30")
    varied = config(SCHEMA2_0, "dataset.units=30", *(f"dataset.tolerances.{k}={v}"
                                          for k, v in spreads.items()))
    nominal = base.base_case().gearbox
    for u in range(30):
        (g0, b0), (g1, b1) = (units_module.unit_parameters(c, u) for c in (base, varied))
        assert b1 == b0  # every draw of schema 2.0 unchanged
        for _, name in DRAWN[:25]:  # the gearbox fields of schema 2.0
            assert getattr(g1, name) == getattr(g0, name), name
        for name in ("coupling_stiffness", "output_shaft_stiffness"):
            assert 0 < abs(getattr(g1, name) / getattr(nominal, name) - 1) <= 0.2
        assert 0 < abs(g1.speed_control_bandwidth / nominal.speed_control_bandwidth - 1) <= 0.1
        assert len(set(g1.bearing_clearances)) == 3  # each planet bearing its own
        assert all(abs(c / b0.clearance - 1) <= 0.15 for c in g1.bearing_clearances)
        assert len(set(g1.bearing_contact_stiffnesses)) == 3
        assert all(abs(k / b0.contact_stiffness - 1) <= 0.05
                   for k in g1.bearing_contact_stiffnesses)
        assert g1.speed_control_damping == nominal.speed_control_damping
    # one spread alone moves its own parameters only
    alone = config(SCHEMA2_0, "dataset.units=30", "dataset.tolerances.speed_loop=0.1")
    g, _ = units_module.unit_parameters(alone, 3)
    g1, _ = units_module.unit_parameters(varied, 3)
    assert g.speed_control_bandwidth == g1.speed_control_bandwidth
    assert g.coupling_stiffness == nominal.coupling_stiffness and g.bearing_clearances == ()


# --- bad input -----------------------------------------------------------------------------

@pytest.mark.parametrize(("override", "field", "words"), [
    (grade("iso_coarse"), "dataset.tolerances.grade", "custom, schema2_0, iso_fine, iso_standard"),
    ("dataset.tolerances.shaft_stiffness=-0.1", "dataset.tolerances.shaft_stiffness",
     "0 <= spread < 1"),
    ("dataset.tolerances.speed_loop=1.0", "dataset.tolerances.speed_loop", "0 <= spread < 1"),
    ("dataset.tolerances.planet_clearance=-0.01", "dataset.tolerances.planet_clearance",
     "0 <= spread < 1"),
    ("dataset.tolerances.planet_contact_stiffness=1.5",
     "dataset.tolerances.planet_contact_stiffness", "0 <= spread < 1"),
    ("gearbox.bearing_clearances=[5e-6,6e-6]", "gearbox.bearing_clearances",
     "one value per planet (3)"),
    ("gearbox.bearing_contact_stiffnesses=[1e10]", "gearbox.bearing_contact_stiffnesses",
     "one value per planet (3)"),
])
def test_bad_input_is_refused_before_any_simulation(override, field, words, tmp_path, capsys,
                                                    monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("simulated before the config was checked")

    monkeypatch.setattr(sim, "simulate", never)
    out = tmp_path / "sub" / "d.h5"
    cfg = compose_generate(f"dataset.output={out}", override)
    with pytest.raises(ParameterError, match=field.replace(".", r"\.")) as err:
        load_config(cfg)
    assert words in str(err.value) and "accepted" in str(err.value)
    assert run(cfg) == EXIT_CONFIG
    assert field in capsys.readouterr().err
    assert not (tmp_path / "sub").exists()


# --- the docs ------------------------------------------------------------------------------

def _tables(path: Path) -> dict[str, list[list[str]]]:
    """Every Markdown table of a file, by its first header cell: its body rows' cells."""
    tables, block = {}, []
    for line in [*path.read_text(encoding="utf-8").splitlines(), ""]:
        if line.strip().startswith("|"):
            block.append([c.strip() for c in line.strip().strip("|").split("|")])
            continue
        if len(block) >= 2:
            tables[block[0][0]] = block[2:]
        block = []
    return tables


def test_the_docs_list_the_added_tolerances_and_the_grades_values():
    import yaml

    docs = CONFIG_DIR.parent / "docs"
    rows = _tables(docs / "DATASET.md")["added tolerance"]
    assert [r[0].strip("`") for r in rows] == list(ToleranceSpace.ADDED_FIELDS)
    defaults = yaml.safe_load((CONFIG_DIR / "dataset" / "default.yaml").read_text())
    for name, params, default, draw in rows:
        name = name.strip("`")
        assert float(default) == defaults["tolerances"][name], name
        assert draw.startswith("relative"), name
        if name in units_module.RELATIVE_ADDED:
            assert {f"`{p}`" for _, p in units_module.RELATIVE_ADDED[name]} \
                <= set(params.replace(",", " ").split()), name
    assert defaults["tolerances"]["grade"] == "iso_standard"  # schema 2.1's
    rows = {r[0].split(" (")[0].split(",")[0]: r for r in
            _tables(docs / "MODEL.md")["quantity (model field)"]}
    gearbox = sim.Gearbox()
    for column, name in ((2, "iso_fine"), (3, "iso_standard")):
        values = grade_values(name, gearbox)
        assert f"{values.pin_error * 1e6:g} um" in rows["pin position"][column], name
        for part in ("sun", "planet", "ring"):
            value = getattr(values, f"eccentricity_{part}") * 1e6
            assert f"{value:.2f} um" in rows[f"{part} eccentricity"][column], (name, part)
        low, high = (1e6 * c for c in values.clearance_range)
        assert f"{low:g}-{high:g} um" in rows["planet bearing radial gap c"][2]
