"""The ``data.*`` settings of a training config (``configs/data/``), read and checked.

Each reader takes the ``data`` node of ``train.py``'s config and returns the value a run
uses, or raises :class:`ConfigError` naming the field and what it accepts, before any
work. Torch-free; ``train.py`` reads every ``data.*`` setting through here.
"""

from __future__ import annotations

import math
from pathlib import Path


class ConfigError(ValueError):
    """The config cannot be run as given (the message names the field)."""


def container(cfg) -> dict:
    from omegaconf import OmegaConf

    return OmegaConf.to_container(cfg, resolve=True) if not isinstance(cfg, dict) else cfg


def extra_train_paths(data) -> list[Path]:
    """``data.extra_train_paths`` (none when absent): files whose records the training
    split adds, but for those of a unit validated or tested on."""
    extra = [Path(str(p)) for p in (data.get("extra_train_paths") or [])]
    for p in extra:
        if not p.is_file():
            raise ConfigError(f"data.extra_train_paths: {p} is no file (accepted dataset "
                              "files to train on besides data.paths)")
    return extra


def paths(data) -> list[Path]:
    paths = data.paths
    if isinstance(paths, (str, Path)):
        paths = [paths]
    paths = [Path(str(p)).expanduser() for p in paths]
    if not paths:
        raise ConfigError("data.paths = []: accepted one or more dataset files")
    for p in paths:
        if not p.is_file():
            raise FileNotFoundError(
                f"data.paths: dataset file {p} does not exist (write one with "
                "`python -m datasets.generate dataset=small`, or set data.paths=[...])")
    return paths


def snr_name(snr) -> str:
    """A validation SNR's name in the metrics' columns: ``clean`` or ``0dB``."""
    return "clean" if snr is None or math.isinf(float(snr)) else f"{float(snr):g}dB"


def val_snrs(data) -> list:
    """``data.val_snr_db``: the SNRs [dB] the checkpoint is chosen across (null in the
    list: clean), or none (the checkpoint chosen at ``data.eval_snr_db``)."""
    values = data.get("val_snr_db")
    if values is None:
        return []
    try:
        snrs = [None if v is None else float(v) for v in values]
    except (TypeError, ValueError):
        snrs = []
    if not snrs or any(v is not None and math.isnan(v) for v in snrs) \
            or len({snr_name(v) for v in snrs}) != len(snrs):
        raise ConfigError(f"data.val_snr_db = {values!r}: accepted null or a list of distinct "
                          "SNRs [dB] (null or inf in it: clean)")
    return [None if v is not None and math.isinf(v) else v for v in snrs]


def scalars(data) -> list[str]:
    """``data.scalars`` checked: names of datasets.features.SCALARS."""
    from datasets.features import check_scalars

    try:
        names = data.get("scalars")
        if names is not None and not isinstance(names, (str, list, tuple)):
            names = container(names)
        names = list(check_scalars(names))
    except ValueError as err:
        raise ConfigError(f"data.{err}") from None
    if "log_rms_re_reference" in names and healthy_reference(data) != "stored":
        raise ConfigError("data.scalars = [..., 'log_rms_re_reference'] reads each record's "
                          "own reference: accepted with data.healthy_reference=stored")
    return names


def record_spectrum(data) -> dict | None:
    """``data.record_spectrum`` checked: None or nfft, bins, floor_db."""
    from datasets.features import check_record_spectrum

    spec = data.get("record_spectrum")
    try:
        return check_record_spectrum(None if spec is None else container(spec))
    except ValueError as err:
        raise ConfigError(f"data.{err}") from None


def noise_on(data) -> str:
    """``data.noise_on`` checked: what the SNRs are set on (absent: each record's power)."""
    from datasets.noise_floor import NOISE_ON

    accepted = (*NOISE_ON, "reference", "vibration")
    value = data.get("noise_on", "record")
    if value not in accepted:
        raise ConfigError(f"data.noise_on = {value!r}: accepted one of {list(accepted)} "
                          "(each record's fluctuation power, the healthy gearbox's "
                          "simulated at its condition, the record's stored healthy "
                          "reference's, or that reference's power above data.noise_cut_factor "
                          "times the speed loop's bandwidth, the gearbox's vibration: "
                          "schema-2 files)")
    return value


def contribution_label(data) -> str:
    """``data.contribution_label`` checked (absent: the energy shares)."""
    from datasets.torch_dataset import CONTRIBUTION_LABELS

    value = data.get("contribution_label", "energy")
    if value not in CONTRIBUTION_LABELS:
        raise ConfigError(f"data.contribution_label = {value!r}: accepted one of "
                          f"{list(CONTRIBUTION_LABELS)}")
    return value


def measured(data) -> bool:
    """``data.measured`` checked: serve the encoder's measured IAS (absent: the true one)."""
    return flag(data, "measured")


def flag(data, name: str) -> bool:
    """``data.<name>`` checked: true or false (absent: false)."""
    value = data.get(name, False)
    if not isinstance(value, bool):
        raise ConfigError(f"data.{name} = {value!r}: accepted true or false")
    return value


HEALTHY_REFERENCES = ("simulated", "stored")
"""``data.healthy_reference``: the nominal gearbox simulated at each condition (``true``
too), or each record's own stored healthy run (schema 2)."""


def reference_channel(data) -> bool:
    """``data.reference_channel`` checked: it reads each record's stored reference."""
    on = flag(data, "reference_channel")
    if on and healthy_reference(data) != "stored":
        raise ConfigError("data.reference_channel = true pairs each input with its record's "
                          "own reference: accepted with data.healthy_reference=stored")
    return on


def reference_runs(data) -> int:
    """``data.reference_runs`` checked (1 when absent): healthy runs a record's stored
    reference averages."""
    runs = data.get("reference_runs", 1)
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise ConfigError(f"data.reference_runs = {runs!r}: accepted an integer >= 1 (the "
                          "healthy runs of a record's unit at its condition averaged)")
    if runs > 1 and healthy_reference(data) != "stored":
        raise ConfigError(f"data.reference_runs = {runs} averages stored healthy runs: "
                          "accepted with data.healthy_reference=stored")
    return runs


def healthy_reference(data) -> str | None:
    """``data.healthy_reference`` checked: "simulated", "stored" or None (false, absent)."""
    value = data.get("healthy_reference", False)
    if value is True:
        return "simulated"
    if value is False or value is None:
        return None
    if value not in HEALTHY_REFERENCES:
        raise ConfigError(f"data.healthy_reference = {value!r}: accepted false, true "
                          f"(simulated) or one of {HEALTHY_REFERENCES}")
    return value
