"""The Hydra configs, the ``python -m sim`` app, its HDF5 record and its figure."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import h5py
import numpy as np
import pytest
from hydra import compose, initialize_config_dir

import sim
import sim.cli
from sim import Bearing, Case, Fault, Gearbox, Operating, Signal
from sim.cli import EXIT_CONFIG, case_from_config, run
from sim.config_files import config_dir
from sim.integrate import SimulationResult
from sim.record import read_record, write_record

REPO = Path(__file__).resolve().parents[2]
CONFIG_DIR = config_dir()
# operating/range_*.yaml hold the dataset generator's ranges, not a point
# (tests/datasets/test_configs.py composes those).
GROUP_FILES = sorted((group, path.stem) for group in ("gearbox", "bearing", "operating",
                                                        "signal", "faults")
                     for path in (CONFIG_DIR / group).glob("*.yaml")
                     if not path.stem.startswith("range_"))


def compose_sim(*overrides: str):
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        return compose(config_name="sim", overrides=list(overrides))


def test_config_dir_is_the_repository_configs():
    assert CONFIG_DIR == REPO / "configs"
    assert (CONFIG_DIR / "sim.yaml").is_file()


def test_default_config_is_the_default_case():
    cfg = compose_sim()
    assert cfg.mode == "run" and cfg.step is None
    assert case_from_config(cfg) == Case()


def test_group_files_hold_every_dataclass_field_at_its_default():
    cfg = compose_sim()
    for key, cls in (("gearbox", Gearbox), ("operating", Operating), ("signal", Signal),
                     ("effects", sim.Effects)):
        assert set(cfg[key]) == set(cls.__dataclass_fields__), key
    # The bearing is a name of the registry (tests/sim/test_bearings.py).
    assert dict(cfg["bearing"]) == {"name": "planet_6305"}
    case = case_from_config(compose_sim("bearing=cwru_6205_de"))
    assert case.bearing == replace(Bearing(), n_balls=9, ball_diameter=0.3126 * 0.0254,
                                   pitch_diameter=1.537 * 0.0254, contact_stiffness=8.77e9)


@pytest.mark.parametrize(("group", "option"), GROUP_FILES)
def test_every_shipped_yaml_builds_a_case(group, option):
    case = case_from_config(compose_sim(f"{group}='{option}'"))
    assert isinstance(case, Case)
    if group == "faults":
        kinds = [f.kind for f in case.faults]
        if option == "healthy":
            assert kinds == []
        elif option in sim.FAULT_KINDS:
            assert kinds == [option]
        else:
            assert len(kinds) >= 2


def test_faults_compose_and_override():
    cfg = compose_sim("faults=[localized_outer,distributed_inner]",
                      "faults.localized_outer.depth=30e-6", "operating.input_speed_rpm=1200",
                      "signal.duration=4")
    case = case_from_config(cfg)
    assert [f.kind for f in case.faults] == ["localized_outer", "distributed_inner"]
    assert case.faults[0].depth == 30e-6
    assert case.faults[1] == Fault("distributed_inner", order=8, amplitude=2e-6)
    assert case.operating.input_speed_rpm == 1200.0 and case.signal.duration == 4.0
    extra = compose_sim("+faults.second={kind: localized_inner, planet: 1, width: 1e-3, "
                        "depth: 1e-5}")
    assert case_from_config(extra).faults == (
        Fault("localized_inner", planet=1, width=1e-3, depth=1e-5),)


@pytest.mark.parametrize(("overrides", "field"), [
    (["+bearing.n_balls=2"], "bearing.n_balls"),
    (["+bearing.n_balls=abc"], "bearing.n_balls"),
    (["bearing.name=skf_9999"], "bearing.name = 'skf_9999' is invalid: accepted one of"),
    (["bearing.name=7"], "bearing.name = 7 is invalid: accepted a string"),
    (["faults=localized_outer", "faults.localized_outer.depth=-1e-6"],
     "faults.localized_outer.depth"),
    (["faults=localized_outer", "faults.localized_outer.planet=5"],
     "faults.localized_outer.planet"),
    (["+faults.x={planet: 1}"], "faults.x.kind"),
    (["+bearing.foo=1"], "bearing has unknown keys ['foo']"),
    (["+foo=1"], "unknown top-level keys ['foo']"),
    (["mode=bogus"], "mode"),
    (["step=1e-3"], "step"),
    (["signal.fs=100"], "signal.fs"),
])
def test_bad_config_exits_2_naming_the_field(overrides, field, tmp_path, capsys):
    cfg = compose_sim(*overrides, f"output_dir={tmp_path}")
    assert run(cfg) == EXIT_CONFIG
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and field in err, err
    assert list(tmp_path.iterdir()) == []


def _modal_available() -> bool:
    try:
        from sim.modal import natural_frequencies  # noqa: F401
    except ImportError:
        return False
    return True


def test_info_mode_prints_the_frequencies(tmp_path, capsys):
    cfg = compose_sim("mode=info", "faults=localized_outer", "operating.input_speed_rpm=1000",
                      f"output_dir={tmp_path}")
    case = case_from_config(cfg)
    if _modal_available():
        assert run(cfg) == 0
    else:  # sim.modal not written yet: the characteristic frequencies come first
        with pytest.raises(ImportError):
            run(cfg)
    out = capsys.readouterr().out
    freqs = sim.characteristic_frequencies(case.gearbox, case.bearing, case.operating)
    for label, value in (("BPFO", freqs.bpfo), ("BPFI", freqs.bpfi), ("BSF", freqs.bsf),
                         ("carrier", freqs.carrier), ("mesh", freqs.mesh)):
        match = re.search(rf"^\s+{label}\s+([0-9.]+)", out, re.MULTILINE)
        assert match, (label, out)
        assert float(match[1]) == pytest.approx(value, abs=1e-4)
    if _modal_available():
        from sim.modal import natural_frequencies

        first = natural_frequencies(case, n=1)[0]
        match = re.search(r"natural frequencies \[Hz\]:\n\s+1\s+([0-9.]+)", out)
        assert match and float(match[1]) == pytest.approx(first, abs=0.01)
    assert list(tmp_path.iterdir()) == []


def _fake_result(case: Case, n: int = 512) -> SimulationResult:
    rng = np.random.default_rng(0)
    t = np.arange(n) / case.signal.fs
    channels = {"carrier_ias": 13.0 + 1e-3 * np.sin(2 * np.pi * 190 * t)
                + 1e-4 * rng.standard_normal(n),
                "bearing_accel": rng.standard_normal((case.gearbox.n_planets, n))}
    return SimulationResult(case=case, fs=case.signal.fs, channels=channels, step=5e-6,
                            static_state=rng.standard_normal(40))


def test_record_round_trip(tmp_path):
    case = Case(faults=(Fault("localized_inner", width=1e-3, depth=2e-5),
                        Fault("distributed_ball", planet=2, order=8, amplitude=1e-6)),
                signal=Signal(fs=10240.0, channels=("carrier_ias", "bearing_accel")),
                name="round_trip")
    result = _fake_result(case)
    path = write_record(tmp_path / "r.h5", result)
    back = read_record(path)
    assert back.case == case and back.fs == result.fs and back.step == result.step
    assert list(back.channels) == ["carrier_ias", "bearing_accel"]
    for name, data in result.channels.items():
        np.testing.assert_array_equal(back.channels[name], data)
        assert back.channels[name].dtype == np.float64
    np.testing.assert_array_equal(back.static_state, result.static_state)
    with h5py.File(path, "r") as f:
        assert f["params/faults"].attrs["n_faults"] == 2
        assert f["params/faults/1"].attrs["kind"] == "distributed_ball"
        assert f["params/faults/1"].attrs["planet"] == 2
        assert bool(f["params/gearbox"].attrs["time_varying_mesh"]) is True
        assert list(f["params/signal"].attrs["channels"]) == ["carrier_ias", "bearing_accel"]
        assert f["bearing_accel"].attrs["units"] == "m/s^2"
        assert f.attrs["created"] and f.attrs["sim_version"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.h5"]


def test_record_write_is_atomic(tmp_path, monkeypatch):
    import sim.record

    case = Case()
    target = tmp_path / "a.h5"
    write_record(target, _fake_result(case))
    before = target.read_bytes()

    def crash(f, result):
        f.attrs["partial"] = 1
        raise RuntimeError("crash while writing")

    monkeypatch.setattr(sim.record, "_write", crash)
    with pytest.raises(RuntimeError, match="crash"):
        write_record(target, _fake_result(case))
    with pytest.raises(RuntimeError, match="crash"):
        write_record(tmp_path / "b.h5", _fake_result(case))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.h5"]
    assert target.read_bytes() == before


def _run_cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sim", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


def test_cli_bad_override_exits_2(tmp_path):
    out = tmp_path / "run"
    proc = _run_cli("+bearing.n_balls=2", f"hydra.run.dir={out}", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "bearing.n_balls" in lines[0], proc.stderr
    assert not list(tmp_path.rglob("*.h5")) and not list(tmp_path.rglob("*.png"))


def test_cli_simulates_and_writes_record_and_figure(tmp_path):
    out = tmp_path / "run"
    proc = _run_cli("faults=localized_outer", "faults.localized_outer.depth=30e-6",
                    "operating.input_speed_rpm=1200", "signal.duration=0.5",
                    "signal.settle_time=0.1", "bearing=cwru_6205_de", "name=outer",
                    f"hydra.run.dir={out}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    h5, png = out / "outer.h5", out / "outer.png"
    assert f"record: {h5}" in proc.stdout and f"figure: {png}" in proc.stdout
    assert "BPFO" in proc.stdout and "wall time" in proc.stdout
    assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with h5py.File(h5, "r") as f:
        fs = f.attrs["fs"]
        assert fs == 5120.0
        assert f["carrier_ias"].shape == (round(0.5 * fs),)
        assert f["carrier_ias"].dtype == np.float64
        assert f.attrs["n_samples"] == round(0.5 * fs)
        assert f.attrs["settle_time"] == 0.1
        assert 0 < f.attrs["step"] <= f["params/signal"].attrs["max_step"]
        assert f["params/operating"].attrs["input_speed_rpm"] == 1200.0
        assert f["params/signal"].attrs["duration"] == 0.5
        assert f["params/bearing"].attrs["n_balls"] == 9
        fault = f["params/faults/0"].attrs
        assert fault["kind"] == "localized_outer" and fault["depth"] == 30e-6
        assert f["frequencies"].attrs["bpfo"] > 0
        ias = f["carrier_ias"][()]
    record = read_record(h5)
    assert record.case.faults[0].depth == 30e-6 and record.case.name == "outer"
    nominal = 2 * math.pi * 1200 / 60 * 17 / (17 + 91)
    assert np.all(np.isfinite(ias)) and ias.mean() == pytest.approx(nominal, rel=1e-3)


def test_figure_of_a_per_planet_channel(tmp_path):
    from sim.figures import record_figure

    case = Case(faults=(Fault("localized_ball", planet=1, width=1e-3, depth=2e-5),),
                signal=Signal(fs=10240.0, channels=("bearing_accel",)))
    result = _fake_result(case, n=2048)
    result.channels.pop("carrier_ias")
    path = record_figure(result, tmp_path / "fig.png")
    assert path == tmp_path / "fig.png" and path.read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.png"]


def test_compare_mode_draws_the_ideal_case_beside_the_realistic_one(tmp_path, capsys):
    cfg = compose_sim("mode=compare", "effects=realistic", "gearbox=unit_iso",
                      "faults=localized_inner", "signal.duration=0.3", "signal.settle_time=0.1",
                      "signal.fs=2560", "name=cmp", f"output_dir={tmp_path}")
    assert run(cfg) == 0
    assert (tmp_path / "cmp_compare.png").stat().st_size > 10_000
    assert "cmp_compare.png" in capsys.readouterr().out
    # The left column is the seed paper's model: no effect and no unit error left.
    ideal = sim.cli.ideal_case(case_from_config(cfg))
    assert ideal.effects == sim.Effects() and ideal == Case(
        signal=ideal.signal, faults=ideal.faults, operating=ideal.operating, name=ideal.name)


def test_compare_mode_refuses_a_bad_encoder_before_simulating(tmp_path, capsys):
    cfg = compose_sim("mode=compare", "encoder.lines=0", f"output_dir={tmp_path}")
    assert run(cfg) == EXIT_CONFIG
    assert "encoder.lines" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())
