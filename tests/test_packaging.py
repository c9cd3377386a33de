"""What a wheel carries: every config folder, found by the apps outside a clone."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from sim import config_files
from sim.config_files import ConfigFolderError, config_dir

ROOT = Path(__file__).resolve().parents[1]
tomllib = pytest.importorskip("tomllib")


def _setuptools():
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_every_config_folder_is_a_package_of_the_wheel():
    tool = _setuptools()
    assert tool["package-dir"] == {config_files.INSTALLED_PACKAGE: "configs"}
    folders = {config_files.INSTALLED_PACKAGE + "".join(
        f".{part}" for part in d.relative_to(ROOT / "configs").parts)
        for d in [ROOT / "configs", *(ROOT / "configs").rglob("*")]
        if d.is_dir() and any(d.glob("*.yaml"))}
    listed = {p for p in tool["packages"] if p.startswith(config_files.INSTALLED_PACKAGE)}
    assert listed == folders
    for package in set(tool["packages"]) - listed:
        assert ROOT.joinpath(*package.split("."), "__init__.py").is_file(), package


def test_every_python_package_is_in_the_wheel():
    """A subpackage left out of the list would be missing from a non-editable install."""
    listed = set(_setuptools()["packages"])
    for top in ("sim", "datasets", "models", "reproduction"):
        for init in (ROOT / top).rglob("__init__.py"):
            assert ".".join(init.parent.relative_to(ROOT).parts) in listed, init


def test_the_source_tree_configs_come_first(monkeypatch):
    monkeypatch.delenv(config_files.ENV_VAR, raising=False)
    assert config_dir() == ROOT / "configs"


def test_the_environment_variable_names_another_folder(monkeypatch, tmp_path):
    for name in config_files.PRIMARY:
        (tmp_path / name).write_text("{}\n")
    monkeypatch.setenv(config_files.ENV_VAR, str(tmp_path))
    assert config_dir() == tmp_path.resolve()
    (tmp_path / "train.yaml").unlink()
    with pytest.raises(ConfigFolderError, match=f"{config_files.ENV_VAR}=.*train.yaml"):
        config_dir()


def test_an_app_without_configs_says_how_to_point_at_them(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv(config_files.ENV_VAR, str(tmp_path))
    with pytest.raises(SystemExit) as stop:
        config_files.run_hydra_app("train", "train", lambda cfg: None)
    assert stop.value.code == 2
    assert f"train: {config_files.ENV_VAR}=" in capsys.readouterr().err


def test_a_non_editable_install_finds_its_configs(tmp_path):
    """The wheel, unpacked into a folder of its own and run from elsewhere, composes the
    simulator's config from the configs it carries (not from this clone)."""
    wheels, target, source = tmp_path / "wheels", tmp_path / "site", tmp_path / "source"
    # A copy, so that the build leaves nothing in the clone and nothing stale goes in.
    top = {".git", ".venv", "data", "outputs", "build", "docs", "tests"}
    anywhere = shutil.ignore_patterns("*.egg-info", "__pycache__", "*.h5")
    shutil.copytree(ROOT, source, ignore=lambda folder, names: set(anywhere(folder, names)) | (
        top & set(names) if Path(folder) == ROOT else set()))
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                            "--no-build-isolation", "-q", "-w", str(wheels), str(source)],
                           capture_output=True, text=True)
    if build.returncode:
        pytest.skip(f"no wheel could be built here: {build.stderr.strip()[-300:]}")
    (wheel,) = wheels.glob("*.whl")
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(target), str(wheel)], check=True, capture_output=True)
    env = {**os.environ, "PYTHONPATH": str(target)}
    env.pop(config_files.ENV_VAR, None)
    found = subprocess.run(
        [sys.executable, "-c", "import sim.config_files as c; print(c.config_dir())"],
        cwd=tmp_path, env=env, capture_output=True, text=True, check=True).stdout.strip()
    assert Path(found) == target / config_files.INSTALLED_PACKAGE
    info = subprocess.run([sys.executable, "-m", "sim", "mode=info"], cwd=tmp_path, env=env,
                          capture_output=True, text=True)
    assert info.returncode == 0, info.stderr
    assert "BPFO" in info.stdout
