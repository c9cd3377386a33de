"""Every shipped config and recipe composes; the recipes say what they replaced.

Generator configs are validated further in tests/datasets/test_configs.py and the
simulator's in tests/sim/test_cli.py; here every option of every group of the three apps
(``sim``, ``generate``, ``train``), archived ones included, and every experiment overlay.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

import train

REPO = Path(__file__).resolve().parents[1]
CONFIGS = REPO / "configs"
APP_GROUPS = {
    "sim": ("gearbox", "bearing", "operating", "signal", "faults", "effects"),
    "generate": ("gearbox", "bearing", "operating", "signal", "effects", "dataset", "executor"),
    "train": ("data", "model", "optimizer", "trainer", "experiment"),
}
# operating/range_*.yaml are the generator's ranges, not one condition for the simulator.
NOT_FOR = {"sim": re.compile(r"^range_")}


def options(group: str) -> list[str]:
    return sorted(p.relative_to(CONFIGS / group).with_suffix("").as_posix()
                  for p in (CONFIGS / group).rglob("*.yaml"))


def compose_app(app: str, *overrides: str, hydra: bool = False):
    with initialize_config_dir(config_dir=str(CONFIGS), version_base="1.3"):
        return compose(config_name=app, overrides=list(overrides), return_hydra_config=hydra)


def plain(cfg) -> dict:
    return OmegaConf.to_container(cfg, resolve=False)


SHIPPED = [(app, group, option) for app, groups in APP_GROUPS.items() for group in groups
           for option in options(group)
           if not (app in NOT_FOR and NOT_FOR[app].match(option))]


@pytest.mark.parametrize(("app", "group", "option"), SHIPPED,
                         ids=[f"{a}:{g}={o}" for a, g, o in SHIPPED])
def test_every_shipped_option_composes(app, group, option):
    cfg = compose_app(app, f"{group}={option}")
    if app == "train":
        length = cfg.data.length or 4096
        model, _ = train.build_model(cfg, length)
        assert model.min_length() <= length


def test_every_group_option_the_makefile_names_exists():
    """The Makefile names recipes: each is a file (one that .gitignore hid once broke make
    demo on a fresh clone)."""
    makefile = (REPO / "Makefile").read_text()
    named = set(re.findall(r"\b(data|model|trainer|optimizer|dataset|operating|executor|"
                           r"experiment|signal)=([A-Za-z_0-9/]+)", makefile))
    assert {("experiment", "benchmark"), ("experiment", "benchmark_operating"),
            ("dataset", "benchmark"), ("experiment", "demo"), ("dataset", "demo")} <= named
    missing = [f"{g}={n}" for g, n in sorted(named) if not (CONFIGS / g / f"{n}.yaml").is_file()]
    assert not missing, missing


@pytest.mark.parametrize(("experiment", "flags"), [
    ("benchmark", ["data=benchmark_reference", "model=wdcnn_welch",
                   "model.tune_thresholds=true", "trainer=benchmark"]),
    ("benchmark_operating", ["data=benchmark_reference_operating", "model=wdcnn_welch",
                             "model.tune_thresholds=true", "trainer=benchmark"]),
    ("demo", ["data=benchmark_reference", "data.paths=[data/demo.h5]", "data.batch_size=16",
              "model=wdcnn_welch", "model.tune_thresholds=true", "trainer=benchmark",
              "trainer.max_epochs=60", "trainer.progress=false"]),
    ("archive/benchmark_20k", ["data=archive/benchmark", "data.paths=[data/benchmark_20k.h5]",
                               "model=wdcnn_welch", "model.tune_thresholds=true",
                               "trainer=benchmark", "trainer.max_epochs=40"]),
    ("archive/benchmark_long", ["data=archive/benchmark_reference_long", "model=wdcnn_welch",
                                "model.tune_thresholds=true", "trainer=benchmark",
                                "trainer.max_epochs=70"]),
    ("archive/without_same_part", ["data=archive/benchmark_without_same_part",
                                   "model=wdcnn_welch", "model.tune_thresholds=true",
                                   "trainer=benchmark", "trainer.max_epochs=60"]),
])
def test_an_experiment_is_the_flags_it_names(experiment, flags):
    """Each overlay is exactly the command line it replaced, and runs in a directory of its
    own (where make's next step reads the checkpoint)."""
    assert plain(compose_app("train", f"experiment={experiment}")) == \
        plain(compose_app("train", *flags))
    run_dir = compose_app("train", f"experiment={experiment}", hydra=True).hydra.run.dir
    assert run_dir.startswith(("outputs/benchmark/", "outputs/demo/"))


def test_the_dataset_recipes_select_their_operating_ranges():
    for name, rpm in (("benchmark", [600.0, 1200.0]), ("demo", [600.0, 1200.0])):
        cfg = compose_app("generate", f"dataset={name}")
        assert list(cfg.operating.input_speed_rpm) == rpm
        assert cfg.dataset.name == name
    # The archived (schema-1 and 2.0) datasets keep their 20-100 N m whatever the group;
    # schema 2.1's default draws 100-500 N m.
    archived = plain(compose_app("generate", "dataset=benchmark", "operating=range_default")
                     ["operating"])
    assert archived == {**plain(compose_app("generate")["operating"]),
                        "load_torque": [20.0, 100.0]}
    assert list(compose_app("generate").operating.load_torque) == [100.0, 500.0]


def test_the_recipe_of_record_reads_whole_records_in_the_order_domain():
    cfg = compose_app("train", "experiment=benchmark")
    assert cfg.data.order_domain and tuple(cfg.data.snr_db) == (-10.0, 40.0)
    assert cfg.data.healthy_reference and list(cfg.data.scalars) == ["mean_speed", "log_rms",
                                                                      "load_torque"]
    model, _ = train.build_model(cfg, cfg.data.length)
    assert model.min_length() == 2048 < cfg.data.length == 2560
    assert model.fixed_length is None and model.spectrum_bins == 512  # reads whole records
    assert model.record_spectrum_bins == 512
    operating = compose_app("train", "experiment=benchmark_operating")
    assert operating.data.split.by == "operating"
    assert (operating.data.split.val_above_rpm, operating.data.split.test_above_rpm) == \
        (900.0, 1100.0)
    assert {**operating.data, "split": cfg.data.split} == {**cfg.data}


def test_the_archived_ablations_differ_from_the_record_by_one_step_each():
    """data=archive/benchmark -> benchmark_spectrum -> benchmark_scalars -> the record's
    benchmark_reference: each adds one input beside the signal, nothing else."""
    steps = [compose_app("train", f"data={name}").data for name in (
        "archive/benchmark", "archive/benchmark_spectrum", "archive/benchmark_scalars",
        "benchmark_reference")]
    added = [{k for k in after if after[k] != before[k]}
             for before, after in zip(steps, steps[1:], strict=False)]
    assert added == [{"record_spectrum"}, {"scalars"}, {"healthy_reference"}]


def test_the_long_records_recipe_fits_the_3_2_s_records():
    """data=archive/benchmark_reference_long keeps the 1.6 s recipe's rules on records of
    3.2 s: training crops of what the slowest record holds, a whole-record spectrum
    zero-padded past the longest record, and its bins reaching the same order (64)."""
    import sim
    from sim.kinematics import characteristic_frequencies

    short = compose_app("train", "data=benchmark_reference")
    long = compose_app("train", "data=archive/benchmark_reference_long")
    base = sim.Case()

    def angle_samples(rpm, duration):
        f = characteristic_frequencies(base.gearbox, base.bearing,
                                       sim.Operating(input_speed_rpm=rpm))
        return duration * f.carrier * long.data.samples_per_rev

    slowest, fastest = angle_samples(600.0, 3.2), angle_samples(1200.0, 3.2)
    assert long.data.length <= slowest < long.data.length + 64
    assert fastest <= long.data.record_spectrum.nfft
    order = {cfg.data.record_spectrum.bins * cfg.data.samples_per_rev
             / cfg.data.record_spectrum.nfft for cfg in (short, long)}
    assert order == {64.0}
    rest = {"paths", "length", "record_spectrum"}
    assert {k: v for k, v in long.data.items() if k not in rest} == \
        {k: v for k, v in short.data.items() if k not in rest}
    ten = compose_app("train", "data=archive/benchmark_reference_long_10k")
    assert list(ten.data.paths) == ["data/benchmark_long_10k.h5"]
    assert {**ten.data, "paths": long.data.paths} == {**long.data}
    operating = compose_app("train", "data=archive/benchmark_reference_long_10k_operating")
    assert operating.data.split == compose_app(
        "train", "data=benchmark_reference_operating").data.split
    assert {**operating.data, "split": ten.data.split} == {**ten.data}


PUBLISHED = Path(__file__).resolve().parents[1] / "docs/benchmark/schema2/cnn_unit_seed0"


def test_the_published_schema2_checkpoint_is_the_recipe_of_record():
    """The committed CNN behind the benchmark's seed-0 rows: trained by
    experiment=benchmark_schema2 (its whole config as the recipe composes it today), split
    by unit as its splits.json says, and loadable without its training state."""
    import json

    from omegaconf import OmegaConf

    from models.learned.checkpoint import load_checkpoint
    from models.learned.cnn_diagnoser import CNNDiagnoser

    state = load_checkpoint(PUBLISHED / "checkpoints/best.pt")
    assert "optimizer" not in state
    recipe = OmegaConf.to_container(compose_app("train", "experiment=benchmark_schema2"),
                                    resolve=True)
    # Fields added to the data config since, at the values that change nothing there.
    added = {"noise_cut_factor": 4.0, "val_snr_db": None, "reference_channel": False}
    added_split = {"folds": None, "fold": 0, "train_units": None, "train_records": None}
    for name, value in added.items():
        assert recipe["data"].pop(name) == value
    for name, value in added_split.items():
        assert recipe["data"]["split"].pop(name) == value
    for section in ("data", "model", "optimizer", "seed"):
        assert state["config"][section] == recipe[section], section
    splits = json.loads((PUBLISHED / "splits.json").read_text())
    assert splits["by"] == "unit" and splits["paths"] == ["data/benchmark_schema2.h5"]
    assert (len(splits["train"]), len(splits["val"]), len(splits["test"])) == (7000, 1500, 1500)
    diag = CNNDiagnoser.from_checkpoint(PUBLISHED / "checkpoints/best.pt", device="cpu")
    assert diag.meta()["preprocess"]["healthy_reference"]["stored"]


V3 = REPO / "docs/benchmark/v3"
#: The run of record's networks, one a split (benchmarks/v3_run.py publishes each as its
#: training ends; those published so far are checked).
V3_SPLITS = [f"fold{k}" for k in range(5)] + ["operating"]
V3_PUBLISHED = [s for s in V3_SPLITS if (V3 / f"cnn_{s}" / "checkpoints/best.pt").is_file()]


def test_the_run_of_record_has_published_its_first_network():
    assert "fold0" in V3_PUBLISHED


@pytest.mark.parametrize("split", V3_PUBLISHED)
def test_each_published_v3_network_is_the_recipe_of_record(split):
    """Each committed network behind the run of record's rows: trained by
    experiment=benchmark_v3 (benchmark_v3_operating) on its split, its whole config as the
    recipe composes it today (the patience the run drivers set, trainer.patience=6), on
    the benchmark's file and the 10,000 more records, no more than 5 MB, without its
    training state, and read by the CNN diagnoser."""
    import json

    from models.learned.checkpoint import load_checkpoint
    from models.learned.cnn_diagnoser import CNNDiagnoser

    folder = V3 / f"cnn_{split}"
    network = folder / "checkpoints/best.pt"
    assert network.stat().st_size <= 5_000_000
    state = load_checkpoint(network)
    assert "optimizer" not in state
    overrides = (["experiment=benchmark_v3_operating"] if split == "operating"
                 else ["experiment=benchmark_v3", f"data.split.fold={split[-1]}"])
    recipe = OmegaConf.to_container(compose_app("train", *overrides, "trainer.patience=6",
                                                "trainer.progress=false"), resolve=True)
    for section in ("data", "model", "optimizer", "seed"):
        assert state["config"][section] == recipe[section], section
    trainer = {k: v for k, v in state["config"]["trainer"].items() if k != "num_threads"}
    assert trainer == {k: v for k, v in recipe["trainer"].items() if k != "num_threads"}
    splits = json.loads((folder / "splits.json").read_text())
    assert splits["paths"] == ["data/benchmark_schema2_1.h5"]
    assert splits["extra_train_paths"] == ["data/benchmark_schema2_1_more.h5"]
    assert splits["by"] == ("operating" if split == "operating" else "unit")
    # the other gearboxes all train on a split by unit; on the split by operating
    # condition only their records at its training speeds
    n_extra = len(splits["extra_train"])
    assert n_extra == 10_000 if split != "operating" else 0 < n_extra < 10_000
    diag = CNNDiagnoser.from_checkpoint(network, device="cpu")
    assert diag.meta()["preprocess"]["healthy_reference"]["stored"]
