"""Fixtures and helpers shared across the test packages."""

import importlib.util
import os
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

ROOT = Path(__file__).resolve().parents[1]
CONFIG_DIR = ROOT / "configs"

try:
    from hypothesis import settings
except ImportError:  # a dev dependency: only the property tests need it
    pass
else:
    # "ci", the default: the same examples on every run (derandomize, no example
    # database), a modest number, no deadline (a first call compiles or opens files).
    # HYPOTHESIS_PROFILE=explore draws new examples on each run, ten times as many.
    settings.register_profile("ci", derandomize=True, database=None, deadline=None,
                              max_examples=50)
    settings.register_profile("explore", deadline=None, max_examples=500)
    settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def load_script(folder: str, name: str):
    """The module ``<folder>/<name>.py`` (``benchmarks`` or ``experiments``), loaded by path.

    Neither folder is an installed package and pytest does not put the
    repository root on sys.path, so a plain import would depend on how pytest
    is run.
    """
    spec = importlib.util.spec_from_file_location(f"_{folder}_{name}",
                                                  ROOT / folder / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # as an import would (dataclasses look it up)
    spec.loader.exec_module(module)
    return module


def load_benchmark(name: str):
    """The module ``benchmarks/<name>.py``: a command a user runs."""
    return load_script("benchmarks", name)


def load_experiment(name: str):
    """The module ``experiments/<name>.py``: a one-off probe behind a documented number."""
    return load_script("experiments", name)


@pytest.fixture(scope="module")
def torch_one_thread():
    """Run torch on one thread for a module's tests.

    The CI machines are small and shared: one thread is the fastest there.
    """
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture(scope="session")
def single_fault_dataset(tmp_path_factory):
    """64 two-second records, healthy or one fault of any kind, at 4 conditions.

    The ideal model on the nominal gearbox (effects=ideal, no units, no reference): the
    records the diagnosers' tests and datasets.healthy_reference (a deterministic
    baseline per condition) were written for.
    """
    out = tmp_path_factory.mktemp("models") / "single.h5"
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
        cfg = compose(config_name="generate", overrides=[
            "dataset=small", "dataset.n_records=64", "dataset.seed=3",
            "dataset.faults.n_faults_weights=[1,3]", "dataset.contributions=false",
            "signal.duration=2.0", "signal.settle_time=0.3", "operating.levels=2",
            "dataset.coherence_nperseg=512", "effects=ideal", "dataset.units=0",
            "dataset.reference=false", "executor=local", "executor.progress=false",
            f"dataset.output={out}"])
    from datasets.generate import generate
    from datasets.schema import load_config

    generate(load_config(cfg))
    return out
