"""Generate a labelled dataset: ``python -m datasets.generate [group=option] [key=value]``.

Hydra app over ``configs/generate.yaml`` (groups gearbox, bearing, operating,
signal, effects, dataset, executor). Examples::

    python -m datasets.generate dataset=small executor=serial
    python -m datasets.generate dataset.n_records=5000 dataset.output=data/big.h5
    python -m datasets.generate dataset=paper_cases operating.levels=3
    python -m datasets.generate dataset=archive/schema1     # every schema-2 addition off
    python -m datasets.generate executor=dask executor.address=tcp://host:8786
    python -m datasets.generate --cfg job        # print the composed config

The same as the console script ``planet-generate``. A bad config exits with
code 2 and one line naming the field, before anything runs or is written.
Rerunning the same command resumes an interrupted run; a different config
into the same output refuses unless ``dataset.overwrite=true``.
"""

from __future__ import annotations

import sys
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from sim import ParameterError

from . import executors
from .labels import class_name
from .output_lock import OutputLock
from .schema import GenerateConfig, load_config
from .store import (
    SCHEMA2_VERSIONS,
    PartStore,
    StoreError,
    assemble,
    out_of_space,
    stored_records,
)
from .units import unit_family

EXIT_CONFIG = 2


def _check_package_name() -> None:
    # Hugging Face's `datasets` shadows ours when both are installed in one environment.
    if not (Path(__file__).resolve().parent / "labels.py").exists():  # pragma: no cover
        raise ImportError("the `datasets` package found is not this project's")


@dataclass
class Summary:
    """What a generation run did."""

    output: Path
    written: int
    skipped: int
    reused: int = 0
    failures: dict = field(default_factory=dict)
    seconds: float = 0.0
    file_bytes: int = 0
    class_counts: dict = field(default_factory=dict)

    def report(self) -> str:
        lines = [f"output      : {self.output}",
                 f"records     : {self.written} written ({self.skipped} already done"
                 + (f", {self.reused} copied from dataset.reuse" if self.reused else "")
                 + f"), {len(self.failures)} failed",
                 f"time        : {self.seconds:.1f} s",
                 f"file size   : {self.file_bytes / 2**20:.2f} MiB"]
        for index, reason in sorted(self.failures.items())[:10]:
            lines.append(f"  failed record {index}: {reason}")
        lines.append("class counts:")
        for cid, count in sorted(self.class_counts.items()):
            lines.append(f"  {cid:3d} {class_name(cid):60s} {count}")
        return "\n".join(lines)


def _progress(total: int, initial: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="rec", disable=not enabled,
                dynamic_ncols=True, desc="records", smoothing=0.1)


def generate(config: GenerateConfig) -> Summary:
    """Simulate every missing record of a config and write its HDF5 file.

    Raises
    ------
    datasets.store.StoreError
        If the output belongs to another config and overwrite is off, another
        generator is writing it (:class:`datasets.output_lock.OutputLocked`), or the
        file system refuses to take more bytes (the finished records are kept).
    """
    ds = config.dataset
    start = time.perf_counter()
    reusable = {path: _reusable(config, path) for path in ds.reuse}  # checked before any work
    parts = PartStore(ds.output)
    with OutputLock(ds.output):
        try:
            return _generate(config, parts, reusable, start)
        except OSError as err:
            if not out_of_space(err):
                raise
            kept = len(parts.done())
            raise StoreError(
                f"{ds.output}: the file system refused to write more ({err}); no "
                f"half-written file is left, and the {kept} finished records are kept in "
                f"{parts.dir}: free space (or raise the quota) and rerun the same command, "
                "which resumes from them") from None


def _generate(config: GenerateConfig, parts: PartStore, reusable: dict,
              start: float) -> Summary:
    from omegaconf import OmegaConf

    ds = config.dataset
    config_yaml = OmegaConf.to_yaml(OmegaConf.create(config.resolved))
    fingerprint = config.fingerprint()
    parts.open(fingerprint, config_yaml, ds.overwrite)
    failed_before = parts.failures() if parts.dir.exists() else {}
    if parts.output.exists() and not failed_before:  # complete (same fingerprint, checked)
        summary = _summarise(config, parts, written=0, skipped=ds.n_records, start=start)
        parts.remove()  # open() made the work directory again; it holds nothing to keep
        return summary
    reused = 0
    for path, indices in reusable.items():
        copy = sorted(set(indices) - parts.done())
        for record in stored_records(path, copy):
            parts.write(record)
        reused += len(copy)
    done = parts.done()
    # A rerun also gives the records that failed last time another chance.
    todo = [i for i in range(ds.n_records) if i not in done]
    attempts: Counter = Counter()
    written = 0
    with _progress(ds.n_records, len(done), config.executor.progress) as bar:
        while todo:
            retry = []
            for result in executors.run(config.executor, config.resolved, todo):
                index = result["index"]
                attempts[index] += 1
                if "error" in result:
                    if attempts[index] <= ds.max_retries:
                        retry.append(index)
                    else:
                        parts.write_failure(index, result["error"])
                        bar.write(f"record {index} failed {attempts[index]} times: "
                                  f"{result['error']}")
                    continue
                parts.write(result)
                written += 1
                bar.update(1)
            todo = sorted(retry)
    finished = sorted(parts.done())
    assemble(parts, finished, fs=config.base_case().signal.fs, config_yaml=config_yaml,
             fingerprint=fingerprint, unit_family=unit_family(config.resolved),
             references=ds.reference)
    summary = _summarise(config, parts, written=written, skipped=len(done) - reused,
                         start=start)
    summary.reused = reused
    _figure(summary, parts.output)
    if not summary.failures:
        parts.remove()
    return summary


def _reusable(config: GenerateConfig, path) -> list[int]:
    """Indices below n_records of the records in ``path``, a file of the same records.

    Raises
    ------
    datasets.store.StoreError
        If ``path`` is missing, unreadable, or made by a config that differs
        in more than ``n_records`` (name, output).
    """
    import h5py
    from omegaconf import OmegaConf

    from .file_check import DatasetFileError, check_dataset_file
    from .schema import fingerprint_of

    try:
        check_dataset_file(path)
    except (DatasetFileError, FileNotFoundError) as err:
        raise StoreError(f"dataset.reuse: {err}") from None
    try:
        with h5py.File(path, "r") as f:
            version = f.attrs.get("schema_version")
            stored = OmegaConf.to_container(OmegaConf.create(f.attrs["config"]))
            indices = [int(i) for i in f["records/index"][:]]
    except (OSError, KeyError) as err:
        raise StoreError(f"dataset.reuse: {path} is not a finished dataset file ({err})") \
            from None
    if version not in SCHEMA2_VERSIONS:
        raise StoreError(f"dataset.reuse: {path} is a schema-{version} file, and only "
                         "schema-2 records can be copied (schema 2 adds "
                         "units, references and the energy-share label): regenerate it, "
                         "or leave it out of dataset.reuse")
    theirs = fingerprint_of(stored, ("n_records",))
    if theirs != config.fingerprint(("n_records",)):
        raise StoreError(f"dataset.reuse: {path} holds other records (its config differs "
                         "from this one in more than dataset.n_records); accepted files "
                         "made by this config with any n_records")
    return [i for i in indices if i < config.dataset.n_records]


def _summarise(config, parts: PartStore, *, written: int, skipped: int,
               start: float) -> Summary:
    import json

    import h5py

    with h5py.File(parts.output, "r") as f:
        counts = Counter(int(c) for c in f["labels/class_id"][:])
        failed = dict(zip((int(i) for i in f["failed/index"][:]),
                          (r.decode() if isinstance(r, bytes) else r
                           for r in f["failed/reason"][:]), strict=True))
        config_yaml = f.attrs["config"]
    sidecar = parts.output.with_suffix(".yaml")
    sidecar.write_text(config_yaml if isinstance(config_yaml, str) else json.dumps(config_yaml))
    return Summary(output=parts.output, written=written, skipped=skipped, failures=failed,
                   seconds=time.perf_counter() - start,
                   file_bytes=parts.output.stat().st_size, class_counts=dict(counts))


def _figure(summary: Summary, output: Path) -> Path:
    """Class counts and operating conditions, saved next to the dataset."""
    import h5py
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with h5py.File(output, "r") as f:
        rpm = f["operating/input_speed_rpm"][:]
        torque = f["operating/load_torque"][:]
        cid = f["labels/class_id"][:]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5), width_ratios=(2, 1))
    ids = sorted(summary.class_counts)
    ax1.bar(range(len(ids)), [summary.class_counts[c] for c in ids])
    ax1.set_xticks(range(len(ids)), [str(c) for c in ids], fontsize=7)
    ax1.set_xlabel("class id (bit k = kind k of sim.FAULT_KINDS)")
    ax1.set_ylabel("records")
    ax1.set_title(f"{len(cid)} records, {len(ids)} classes")
    sc = ax2.scatter(rpm, torque, c=[bin(int(c)).count("1") for c in cid], s=8, cmap="viridis")
    fig.colorbar(sc, ax=ax2, label="faults in the record")
    ax2.set_xlabel("input speed [rpm]")
    ax2.set_ylabel("load torque [N m]")
    ax2.set_title("operating conditions")
    fig.tight_layout()
    path = output.with_suffix(".png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def run(cfg) -> int:
    """Validate, generate, print the summary; the exit code."""
    try:
        config = load_config(cfg)
    except ParameterError as err:
        print(f"generate: invalid configuration: {err}", file=sys.stderr)
        return EXIT_CONFIG
    try:
        summary = generate(config)
    except StoreError as err:
        print(f"generate: {err}", file=sys.stderr)
        return EXIT_CONFIG
    print(summary.report())
    print(f"figure      : {summary.output.with_suffix('.png')}")
    return 1 if summary.failures else 0


def _hydra_main(cfg) -> None:
    code = run(cfg)
    if code:
        sys.exit(code)


def main() -> None:
    """Entry point of ``python -m datasets.generate`` and ``planet-generate``."""
    _check_package_name()
    from sim.config_files import run_hydra_app

    run_hydra_app("generate", "generate", _hydra_main)


if __name__ == "__main__":
    main()
