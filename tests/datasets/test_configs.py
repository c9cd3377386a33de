"""Every shipped generator config composes and validates; bad configs fail first."""

from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from datasets.generate import EXIT_CONFIG, run
from datasets.schema import load_config
from sim import FAULT_KINDS, ParameterError

CONFIG_DIR = Path(__file__).resolve().parents[2] / "configs"
GENERATOR_GROUPS = ("gearbox", "bearing", "operating", "signal", "effects", "dataset", "executor")
OPTIONS = sorted((group, p.relative_to(CONFIG_DIR / group).with_suffix("").as_posix())
                 for group in GENERATOR_GROUPS for p in (CONFIG_DIR / group).rglob("*.yaml"))


def compose_generate(*overrides):
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        return compose(config_name="generate", overrides=list(overrides))


@pytest.mark.parametrize(("group", "option"), OPTIONS)
def test_every_shipped_option_composes_and_validates(group, option, tmp_path):
    extra = ["executor.address=tcp://127.0.0.1:8786"] if (group, option) == ("executor",
                                                                             "dask") else []
    cfg = compose_generate(f"{group}={option}", f"dataset.output={tmp_path}/d.h5", *extra)
    config = load_config(cfg)
    assert config.dataset.n_records >= 1
    assert config.base_case().signal.fs > 0


@pytest.mark.parametrize(("override", "field"), [
    ("dataset.faults.kinds=[distributed_inner,spall]", "dataset.faults.kinds"),
    ("operating.input_speed_rpm=[1200,600]", "operating.input_speed_rpm"),
    ("operating.load_torque=[50,50,60]", "operating.load_torque"),
    ("dataset.severity.spall_depth=[-1e-6,1e-5]", "dataset.severity.spall_depth"),
    ("dataset.severity.waviness_amplitude=[1e-6,-1e-6]", "dataset.severity.waviness_amplitude"),
    ("dataset.n_records=0", "dataset.n_records"),
    ("dataset.n_records=many", "dataset.n_records"),
    ("dataset.output={blocker}/d.h5", "dataset.output"),  # under a plain file
    ("signal.fs=400", "signal.fs"),
    ("operating.input_speed_rpm=[600,12000]", "signal.fs"),  # mesh at 2865 Hz
    ("dataset.faults.planets=[0,3]", "dataset.faults.planets"),
    ("dataset.faults.presets=[inner_pair,outer_triple]", "dataset.faults.presets"),
    ("executor.kind=cloud", "executor.kind"),
    ("+bearing.n_balls=2", "bearing.n_balls"),
    ("bearing.name=skf_9999", "bearing.name"),
    ("dataset.severity.waviness_order=[7,7]", "dataset.severity.waviness_order"),
    ("+dataset.faults.exclude=[[distributed_inner,spall]]", "dataset.faults.exclude"),
    ("+dataset.faults.exclude=[[distributed_inner,distributed_inner]]",
     "dataset.faults.exclude"),
    ("+dataset.faults.exclude=[[distributed_inner]]", "dataset.faults.exclude"),
    # with the three same-part pairs excluded no record can hold four faults
    ("+dataset.faults.exclude=[[distributed_inner,localized_inner],"
     "[distributed_outer,localized_outer],[distributed_ball,localized_ball]] "
     "dataset.faults.n_faults_weights=[1,2,2,1,1]", "dataset.faults.n_faults_weights"),
])
def test_bad_config_names_the_field_and_writes_nothing(override, field, tmp_path, capsys):
    out = tmp_path / "sub" / "d.h5"
    blocker = tmp_path / "blocker"
    blocker.write_text("a file, not a directory")
    override = override.format(blocker=blocker).split(" ")
    overrides = [f"dataset.output={out}", *override] if "output" not in override[0] \
        else override
    cfg = compose_generate(*overrides)
    with pytest.raises(ParameterError, match=field.replace(".", r"\.")):
        load_config(cfg)
    assert run(cfg) == EXIT_CONFIG
    assert field in capsys.readouterr().err
    assert not (tmp_path / "sub").exists()


def _benchmark_config(name, tmp_path, *overrides):
    out = tmp_path / f"{name.replace('/', '_')}.h5"
    return load_config(compose_generate(f"dataset={name}", f"dataset.output={out}", *overrides))


def test_the_20k_benchmark_holds_the_benchmarks_records(tmp_path):
    """configs/dataset/archive/benchmark_20k.yaml differs from benchmark.yaml in n_records
    only, so its record i is the benchmark's and dataset.reuse may copy the benchmark's file."""
    ten, twenty = (_benchmark_config(name, tmp_path)
                   for name in ("benchmark", "archive/benchmark_20k"))
    assert (ten.dataset.n_records, twenty.dataset.n_records) == (10_000, 20_000)
    assert ten.fingerprint(("n_records",)) == twenty.fingerprint(("n_records",))
    assert ten.fingerprint() != twenty.fingerprint()


def test_the_long_benchmark_holds_the_benchmarks_cases_at_twice_the_length(tmp_path):
    """configs/dataset/archive/benchmark_long.yaml (which selects signal=archive/dataset_long)
    draws the benchmark's records 0-4999 (the same seed and fault space) and simulates each
    for 3.2 s."""
    from datasets.sampling import draw_record

    long = _benchmark_config("archive/benchmark_long", tmp_path)
    ten = _benchmark_config("benchmark", tmp_path, "signal=archive/dataset_long")
    short = _benchmark_config("benchmark", tmp_path)
    assert long.dataset.n_records == 5_000 and long.base_case().signal.duration == 3.2
    assert {**long.resolved["signal"], "duration": 1.6} == short.resolved["signal"]
    assert ten.fingerprint(("n_records",)) == long.fingerprint(("n_records",))
    for i in (0, 1, 4_999):
        assert draw_record(long, i) == draw_record(ten, i)


def test_the_long_benchmark_at_10k_extends_the_long_benchmark(tmp_path):
    """configs/dataset/archive/benchmark_long_10k.yaml differs from benchmark_long.yaml in
    n_records only (so dataset.reuse copies its 5,000 records) and draws the benchmark's
    10,000 cases."""
    from datasets.sampling import draw_record

    ten = _benchmark_config("benchmark", tmp_path)
    five, long = (_benchmark_config(name, tmp_path)
                  for name in ("archive/benchmark_long", "archive/benchmark_long_10k"))
    assert long.dataset.n_records == 10_000 and long.base_case().signal.duration == 3.2
    assert five.fingerprint(("n_records",)) == long.fingerprint(("n_records",))
    assert five.fingerprint() != long.fingerprint()
    for i in (0, 5_000, 9_999):
        assert draw_record(long, i) == draw_record(ten, i)


SAME_PART = ("+dataset.faults.exclude=[[distributed_inner,localized_inner],"
             "[distributed_outer,localized_outer],[distributed_ball,localized_ball]]")


def test_excluded_pairs_are_never_drawn_and_nothing_else_changes(tmp_path):
    """dataset.faults.exclude: no record holds an excluded pair; a draw without one is the
    draw of the config without exclude (the same stream), so records that never met an
    excluded pair are the benchmark's own."""
    from datasets.sampling import draw_record
    from models.metrics import same_part_compound

    base, without = (load_config(compose_generate(
        "dataset=benchmark", "operating=range_benchmark", f"dataset.output={tmp_path}/d.h5",
        *extra)) for extra in ((), (SAME_PART,)))
    assert without.dataset.faults.largest_allowed() == 3
    assert base.fingerprint() != without.fingerprint()
    def multi_hot(spec):
        return np.isin(FAULT_KINDS, [fault.kind for fault in spec.faults])[None]

    unchanged, n_faults = 0, []
    for i in range(600):
        drawn, theirs = draw_record(without, i), draw_record(base, i)
        assert not same_part_compound(multi_hot(drawn))[0], f"record {i}: {drawn.faults}"
        n_faults.append(len(drawn.faults))
        if not same_part_compound(multi_hot(theirs))[0]:
            assert drawn == theirs
            unchanged += 1
    # unchanged: healthy 1/6, one fault 1/3, 12 of 15 pairs of 1/3, 8 of 20 triples of 1/6
    assert 0.78 < unchanged / 600 < 0.88            # 0.833
    assert 1.35 < np.mean(n_faults) < 1.65          # the number of faults as before, 1.5


def test_the_stored_config_holds_the_named_bearings_fields(tmp_path):
    """A dataset's stored config names its bearing and writes out every field it was made
    with, so that it rebuilds the records' bearing whatever the registry later holds; the
    fingerprint follows the fields, not the name (files stored before the registry have none)."""
    from dataclasses import asdict, replace

    from datasets.schema import fingerprint_of
    from sim import named_bearing

    out = f"dataset.output={tmp_path}/d.h5"
    config = load_config(compose_generate("bearing=cwru_6205_de", "+bearing.clearance=1e-5",
                                          out))
    bearing = replace(named_bearing("cwru_6205_de").bearing, clearance=1e-5)
    assert config.resolved["bearing"] == {"name": "cwru_6205_de", **asdict(bearing)}
    assert config.base_case().bearing == bearing
    again = load_config(config.resolved)  # as a worker, or a reader of the file, does
    assert again.base_case().bearing == bearing and again.resolved == config.resolved
    unnamed = {**config.resolved, "bearing": asdict(bearing)}
    assert fingerprint_of(unnamed) == config.fingerprint()
    default = load_config(compose_generate(out))
    assert default.resolved["bearing"]["name"] == "planet_6305"
    assert default.fingerprint() != config.fingerprint()


def test_the_fault_stream_key_reaches_the_records_and_only_identity_moves_the_fingerprint(
        tmp_path):
    """effects.fault_streams is a field of the records' effects; at schema 2.0's value
    (list_position) a config hashes as one written before the field existed, so the files
    made before it keep their fingerprint; identity gives other records, another hash."""
    from datasets.sampling import draw_record
    from datasets.schema import fingerprint_of

    out = f"dataset.output={tmp_path}/d.h5"
    old, new = (load_config(compose_generate("dataset=small", out,
                                             f"effects.fault_streams={key}"))
                for key in ("list_position", "identity"))
    assert draw_record(new, 3).case(new).effects.fault_streams == "identity"
    assert draw_record(old, 3).case(old).effects.fault_streams == "list_position"
    before = dict(old.resolved)
    before["effects"] = {k: v for k, v in before["effects"].items() if k != "fault_streams"}
    assert fingerprint_of(before) == old.fingerprint() != new.fingerprint()
