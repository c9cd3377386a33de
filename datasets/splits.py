"""Train / validation / test splits of one or more dataset files, by record.

Records are named by **global record ids**: the files are concatenated in the
order given, so record ``r`` of file ``k`` has the id ``offsets[k] + r``
(:func:`read_table` gives the offsets; with one file the id is the row).
Every split is a sorted int64 array of such ids, and the splits are
disjoint and cover every record. A split holds whole records: pass it as
``records=`` to :class:`datasets.torch_dataset.IASDataset`, which cuts
windows of only those records, so the windows of one record never land in
two splits.

Three ways to split (:func:`split_records`):

- ``by="record"``: a seeded random permutation, stratified by class id so
  that each class is spread over the splits in proportion;
- ``by="unit"``: by unit (the gearbox a record was made on, ``records/unit``):
  every unit's records in one split, so a network is tested on gearboxes it
  never saw; seeded, the splits' record counts close to the fractions, the
  classes spread as evenly as whole units allow;
- ``by="operating"``: by operating condition, for generalisation tests: the
  test split holds the fastest conditions (input speeds above every speed
  of the training split), the validation split the next band down, training
  the rest; a condition (input speed, load torque) is never in two splits.

This module reads only the small per-record arrays (labels, operating
conditions), and the signals only to check each file once before any work
(:func:`read_table`'s ``scan_samples``, :mod:`datasets.file_check`); it does not
import torch.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

SPLITS = ("train", "val", "test")
SPLIT_BY = ("record", "unit", "operating")


@dataclass(frozen=True)
class RecordTable:
    """The per-record metadata of one or more dataset files, concatenated.

    Attributes
    ----------
    paths : tuple of Path
        The files, in the order given.
    offsets : ndarray of int64, shape (n_files + 1,)
        Global id of the first record of each file; the last entry is the
        total number of records.
    fs : float
        Sampling rate shared by every file [Hz].
    n_samples : int
        Samples per record shared by every file.
    class_id, kinds, contributions, contributions_coherence, interaction, planet : ndarray
        Labels (see :mod:`datasets.store`), one row per global record id
        (``contributions`` is a schema-1.1 file's coherence label, the only one it has;
        its ``interaction`` is NaN).
    input_speed_rpm : ndarray of float64
        Input speed of each record [rpm].
    load_torque : ndarray of float64
        Load torque of each record [N m].
    nominal_speed : ndarray of float64
        Nominal carrier speed of each record [rad/s], the offset of its stored
        signal.
    unit : ndarray of int32
        ``records/unit`` of each record (-1: the nominal gearbox, no unit drawn; every
        record of a schema-1.1 file).
    unit_group : ndarray of int64
        A global id of each record's unit: records of one unit share it, across files
        of the same unit population (root attribute ``unit_family``); a record
        without a unit has a group of its own.
    encoder_seed, reference_encoder_seed : ndarray of uint64
        The seeds of each record's and its reference's encoder jitter (0 in a
        schema-1.1 file).
    has_references : tuple of bool
        Whether each file holds ``references``.
    schema_version : str
        The files' schema version (they all have one).
    """

    paths: tuple[Path, ...]
    offsets: np.ndarray
    fs: float
    n_samples: int
    class_id: np.ndarray
    kinds: np.ndarray
    contributions: np.ndarray
    contributions_coherence: np.ndarray
    interaction: np.ndarray
    planet: np.ndarray
    input_speed_rpm: np.ndarray
    load_torque: np.ndarray
    nominal_speed: np.ndarray
    unit: np.ndarray
    unit_group: np.ndarray
    encoder_seed: np.ndarray
    reference_encoder_seed: np.ndarray
    has_references: tuple[bool, ...]
    schema_version: str

    @property
    def n_records(self) -> int:
        """Total number of records over every file."""
        return int(self.offsets[-1])

    def locate(self, ids) -> tuple[np.ndarray, np.ndarray]:
        """File index and row in that file of global record ids."""
        ids = np.asarray(ids, dtype=np.int64)
        file = np.searchsorted(self.offsets, ids, side="right") - 1
        return file, ids - self.offsets[file]


def as_paths(path_or_paths) -> tuple[Path, ...]:
    """One path or a sequence of paths, as a tuple of Path (at least one)."""
    if isinstance(path_or_paths, (str, os.PathLike)):
        paths = (Path(path_or_paths),)
    elif isinstance(path_or_paths, Sequence) and all(
            isinstance(p, (str, os.PathLike)) for p in path_or_paths):
        paths = tuple(Path(p) for p in path_or_paths)
    else:
        raise ValueError(f"paths = {path_or_paths!r}: accepted a path or a sequence of paths")
    if not paths:
        raise ValueError("paths = []: accepted at least one dataset file")
    return paths


def check_file(path: Path, f: h5py.File, *, scan_samples: bool = True) -> str:
    """The schema version of an open file, checked whole before it is read.

    Schema 2.0 and 1.1 files are read (see :data:`datasets.store.READABLE_VERSIONS`).
    The checks are :func:`datasets.file_check.check_dataset_file`'s: every dataset with
    its shape and dtype, and with ``scan_samples`` every sample finite.

    Raises
    ------
    datasets.file_check.DatasetFileError
        A ValueError naming the file, what is wrong and what to do.
    """
    from .file_check import check_open_file  # imports sim

    return check_open_file(path, f, scan_samples=scan_samples)


def open_file(path: Path) -> h5py.File:
    """Open a dataset file read-only, with clear errors for a missing, empty, foreign or
    truncated file (:func:`datasets.file_check.open_dataset_file`); its contents are
    checked by :func:`check_file`."""
    from .file_check import open_dataset_file

    return open_dataset_file(path)


def read_table(path_or_paths, *, scan_samples: bool = True) -> RecordTable:
    """Read and check the per-record metadata of one or more files.

    Parameters
    ----------
    path_or_paths : path or sequence of paths
        Dataset files (:mod:`datasets.store` layout), concatenated in order.
    scan_samples : bool
        Also read every file's signals (and references) once, in blocks, to refuse
        NaN and infinite samples and unreadable chunks before any work
        (:func:`check_file`); they are not kept.

    Raises
    ------
    FileNotFoundError
        If a file does not exist (the message names it).
    ValueError
        A :class:`datasets.file_check.DatasetFileError` for a file that is empty,
        not HDF5, truncated or corrupt, lacks a dataset or attribute, has one of
        the wrong shape or dtype, holds non-finite samples, or has a
        ``schema_version`` not among :data:`datasets.store.READABLE_VERSIONS`
        (2.0, and 1.1 read with the fields it has); a ValueError if the files
        differ in schema version, sampling rate, samples per record or
        fault-kind order.
    """
    from .store import SCHEMA2_VERSIONS, schema1_fields

    paths = as_paths(path_or_paths)
    counts, fields, first, length = [], {}, None, None
    groups: dict = {}
    has_references: list[bool] = []
    names = ("class_id", "kinds", "contributions", "planet")
    for path in paths:
        with open_file(path) as f:
            version = check_file(path, f, scan_samples=scan_samples)
            n, n_samples = (int(x) for x in f["signals"].shape)
            meta = {"path": path, "fs": float(f.attrs["fs"]),
                    "fault_kinds": json.loads(f.attrs["fault_kinds"]),
                    "schema_version": version}
            if first is None:
                first = meta
            for key, what in (("fs", "sampling rate fs [Hz]"),
                              ("fault_kinds", "fault-kind order"),
                              ("schema_version", "schema version (whose contribution labels "
                               "differ)")):
                if meta[key] != first[key]:
                    raise ValueError(f"{path} has {what} {meta[key]!r} but {first['path']} "
                                     f"has {first[key]!r}: accepted files that agree")
            if n and length is None:
                length = (path, n_samples)
            elif n and n_samples != length[1]:
                raise ValueError(f"{path} has n_samples = {n_samples} per record but "
                                 f"{length[0]} has {length[1]}: accepted files whose "
                                 "records have one length")
            counts.append(n)
            for name in names:
                fields.setdefault(name, []).append(f[f"labels/{name}"][:])
            if version in SCHEMA2_VERSIONS:
                more = {"contributions_coherence": f["labels/contributions_coherence"][:],
                        "interaction": f["labels/interaction"][:],
                        "unit": f["records/unit"][:],
                        "encoder_seed": f["records/encoder_seed"][:],
                        "reference_encoder_seed": f["records/reference_encoder_seed"][:]}
                family = f.attrs.get("unit_family") or f"file:{path.resolve()}"
            else:
                more = {"contributions_coherence": fields["contributions"][-1].copy(),
                        **schema1_fields(n), "encoder_seed": np.zeros(n, np.uint64),
                        "reference_encoder_seed": np.zeros(n, np.uint64)}
                family = f"file:{path.resolve()}"
            has_references.append("references" in f)
            for name, values in more.items():
                fields.setdefault(name, []).append(values)
            for name in ("input_speed_rpm", "load_torque"):
                fields.setdefault(name, []).append(f[f"operating/{name}"][:])
            fields.setdefault("nominal_speed", []).append(f["records/nominal_speed"][:])
            # One group per unit of a population; a record without a unit its own.
            keys = [(family, int(u)) if u >= 0 else (f"file:{path.resolve()}", -1 - row)
                    for row, u in enumerate(more["unit"])]
            fields.setdefault("unit_group", []).append(
                np.array([groups.setdefault(k, len(groups)) for k in keys], np.int64))
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    return RecordTable(paths=paths, offsets=offsets, fs=first["fs"],
                       n_samples=length[1] if length else 0,
                       schema_version=first["schema_version"],
                       has_references=tuple(has_references),
                       **{k: np.concatenate(v) for k, v in fields.items()})


def _check_fractions(fractions) -> np.ndarray:
    try:
        frac = np.asarray(fractions, dtype=float)
    except (TypeError, ValueError):
        frac = np.array([np.nan])
    if frac.shape != (3,) or not np.all(np.isfinite(frac)) or np.any(frac < 0) \
            or abs(frac.sum() - 1.0) > 1e-6:
        raise ValueError(f"fractions = {fractions!r}: accepted three numbers >= 0 "
                         "(train, val, test) that sum to 1")
    return frac


def _apportion(n: int, frac: np.ndarray) -> np.ndarray:
    """Integer counts summing to n, closest to n * frac (largest remainders)."""
    quota = n * frac
    counts = np.floor(quota).astype(np.int64)
    order = np.argsort(-(quota - counts), kind="stable")
    counts[order[: n - counts.sum()]] += 1
    return counts


def _stratified_counts(class_sizes: np.ndarray, frac: np.ndarray,
                       rng: np.random.Generator) -> np.ndarray:
    """Records of each class per split, (n_classes, 3): see :func:`split_records`."""
    quota = class_sizes[:, None] * frac[None, :]
    alloc = np.floor(quota).astype(np.int64)
    if frac[0] > 0:  # every class first gets a training record
        short = (alloc[:, 0] == 0) & (class_sizes > 0)
        alloc[short, 0] = 1
        for c in np.flatnonzero(alloc.sum(1) > class_sizes):
            alloc[c, 1 + np.argmax(alloc[c, 1:])] -= 1
    need = _apportion(int(class_sizes.sum()), frac) - alloc.sum(0)
    left = class_sizes - alloc.sum(1)
    tiebreak = rng.random(quota.shape) * 1e-9
    while left.sum() > 0:
        score = quota - alloc + tiebreak
        score[left == 0] = -np.inf
        open_ = need > 0
        pick = np.where(open_[None, :], score, -np.inf)
        if not np.isfinite(pick).any():  # every split is full: the largest deficit
            pick = score
        c, s = np.unravel_index(np.argmax(pick), pick.shape)
        alloc[c, s] += 1
        left[c] -= 1
        need[s] -= 1
    return alloc


def _split_by_record(table: RecordTable, frac, rng, stratify: bool) -> dict:
    n = table.n_records
    if not stratify:
        perm = rng.permutation(n)
        counts = np.cumsum(_apportion(n, frac))
        parts = np.split(perm, counts[:-1])
        return {name: np.sort(p) for name, p in zip(SPLITS, parts, strict=True)}
    classes, inverse = np.unique(table.class_id, return_inverse=True)
    sizes = np.bincount(inverse, minlength=classes.size)
    alloc = _stratified_counts(sizes, frac, rng)
    out = {name: [] for name in SPLITS}
    for c in range(classes.size):
        members = rng.permutation(np.flatnonzero(inverse == c))
        for name, part in zip(SPLITS, np.split(members, np.cumsum(alloc[c])[:-1]),
                              strict=True):
            out[name].append(part)
    return {name: np.sort(np.concatenate(v)).astype(np.int64) if v else
            np.zeros(0, np.int64) for name, v in out.items()}


def _unit_counts(table: RecordTable):
    """Each unit group's records and records per class, and each record's group."""
    groups, inverse = np.unique(table.unit_group, return_inverse=True)
    sizes = np.bincount(inverse, minlength=groups.size)
    classes, cls = np.unique(table.class_id, return_inverse=True)
    counts = np.zeros((groups.size, classes.size), np.int64)
    np.add.at(counts, (inverse, cls), 1)
    return sizes, counts, inverse


def _assign_units(sizes, counts, frac, rng, stratify: bool) -> np.ndarray:
    """The part (of ``len(frac)``) each unit goes to, greedily: see :func:`split_records`."""
    target = sizes.sum() * frac                              # records per part
    class_target = counts.sum(0)[None, :] * frac[:, None]  # (parts, n_classes)
    assigned = np.zeros(frac.size)
    class_assigned = np.zeros((frac.size, counts.shape[1]))
    weight = 1.0 if stratify else 0.0
    # Largest units first (ties in a seeded random order), each to the part whose
    # squared shortfalls it reduces most: records first, classes beside them.
    order = np.lexsort((rng.permutation(sizes.size), -sizes))
    part_of = np.empty(sizes.size, np.int64)
    for g in order:
        cost = ((assigned + sizes[g] - target) ** 2 - (assigned - target) ** 2
                + weight * (((class_assigned + counts[g] - class_target) ** 2
                             - (class_assigned - class_target) ** 2).sum(1)))
        cost[frac == 0] = np.inf
        s = int(np.argmin(cost))
        part_of[g] = s
        assigned[s] += sizes[g]
        class_assigned[s] += counts[g]
    return part_of


def _split_by_unit(table: RecordTable, frac, rng, stratify: bool) -> dict:
    """Whole units to splits, greedily: see :func:`split_records`."""
    sizes, counts, inverse = _unit_counts(table)
    record_split = _assign_units(sizes, counts, frac, rng, stratify)[inverse]
    ids = np.arange(table.n_records, dtype=np.int64)
    return {name: ids[record_split == k] for k, name in enumerate(SPLITS)}


def _unit_fold(table: RecordTable, frac, seed: int, stratify: bool, folds: int,
               fold: int) -> dict:
    """Fold ``fold`` of ``folds``: its dealt units in test, the others split between
    train and val in the shares ``frac[:2]`` (see :func:`split_records`)."""
    sizes, counts, inverse = _unit_counts(table)
    if not 2 <= folds <= sizes.size:
        raise ValueError(f"folds = {folds!r}: accepted 2 <= folds <= the {sizes.size} units")
    deal = _assign_units(sizes, counts, np.full(folds, 1.0 / folds),
                         np.random.default_rng(np.random.SeedSequence(seed)), stratify)
    rest = np.flatnonzero(deal != fold)
    shares = np.array([frac[0], frac[1], 0.0]) / (frac[0] + frac[1])
    part = np.full(sizes.size, 2, np.int64)  # the fold's own units: test
    part[rest] = _assign_units(sizes[rest], counts[rest], shares, np.random.default_rng(
        np.random.SeedSequence(seed, spawn_key=(fold,))), stratify)
    record_split = part[inverse]
    ids = np.arange(table.n_records, dtype=np.int64)
    return {name: ids[record_split == k] for k, name in enumerate(SPLITS)}


def _top_band(speeds: np.ndarray, n_cond: np.ndarray, target: float, wanted: bool) -> int:
    """How many of the fastest distinct speeds to take for ~target conditions.

    At least one when ``wanted`` and more than one speed is left; always
    leaves at least one speed below.
    """
    m = speeds.size
    if m <= 1 or not wanted:
        return 0
    above = np.cumsum(n_cond[::-1])[: m - 1]  # conditions in the top 1..m-1 speeds
    k = int(np.argmin(np.abs(above - target))) + 1
    return max(k, 1)


def _split_by_operating(table: RecordTable, frac, test_above_rpm, val_above_rpm) -> dict:
    rpm, torque = table.input_speed_rpm, table.load_torque
    cond = np.unique(np.stack([rpm, torque], axis=1), axis=0)
    speeds, n_cond = np.unique(cond[:, 0], return_counts=True)
    total = cond.shape[0]
    if test_above_rpm is None:
        k = _top_band(speeds, n_cond, frac[2] * total, frac[2] > 0)
        test_above_rpm = speeds[-k - 1] if k else np.inf
    if val_above_rpm is None:
        below = speeds <= test_above_rpm
        k = _top_band(speeds[below], n_cond[below], frac[1] * total, frac[1] > 0)
        val_above_rpm = speeds[below][-k - 1] if k else test_above_rpm
    ids = np.arange(table.n_records, dtype=np.int64)
    test = rpm > test_above_rpm
    val = (rpm > val_above_rpm) & ~test
    return {"train": ids[~test & ~val], "val": ids[val], "test": ids[test]}


def split_records(path_or_paths, fractions=(0.7, 0.15, 0.15), seed: int = 0,
                  by: str = "record", *, stratify: bool = True,
                  test_above_rpm: float | None = None,
                  val_above_rpm: float | None = None, folds: int | None = None,
                  fold: int = 0) -> dict[str, np.ndarray]:
    """Split the records of one or more files into train, val and test.

    Parameters
    ----------
    path_or_paths : path or sequence of paths
        Dataset files (:mod:`datasets.store` layout), concatenated in order.
    fractions : (float, float, float)
        Shares of train, val and test, each >= 0, summing to 1. With
        ``by="record"`` they are shares of records; with ``by="operating"``
        shares of the distinct operating conditions.
    seed : int
        Seed of the permutation (``by="record"`` and ``by="unit"``; the
        operating split is deterministic).
    by : {"record", "unit", "operating"}
        ``"record"``: a seeded random permutation of the records. With
        ``stratify`` (the default) each class id is spread over the splits in
        proportion to ``fractions``: a class of n records gets ``floor(n f)``
        per split, and the records left over go where the largest remainder
        is, as long as the split is under its overall share
        (``round(N f)``). Tiny classes go to train first: every class with a
        record gets at least one training record (when ``fractions[0] > 0``),
        so a class of one record is only in train. On a dataset of many rare
        classes the val and test shares therefore come out below
        ``fractions``. Without ``stratify``, the permutation is cut at the
        overall shares exactly.

        ``"unit"``: by unit (``records/unit``; :attr:`RecordTable.unit_group`
        across files): a unit's records are never in two splits. The units,
        largest first (ties in an order seeded by ``seed``), go one at a time
        to the split where they reduce most the squared shortfall of records,
        ``(n_s - N f_s)^2``, plus (with ``stratify``) the squared shortfalls
        of each class, ``sum_c (n_sc - N_c f_s)^2``; a split of fraction 0
        gets none. The record counts come out close to the fractions (within
        about one unit's size) and every class spread about as evenly as
        whole units allow: a unit's classes come with it, so with few units
        a rare class may sit in one split. Records without a unit (-1: a
        dataset of ``dataset.units = 0``, or a schema-1.1 file) are units of
        one record each, so such a file is split by record.

        ``"operating"``: by operating condition, the pair (input speed
        [rpm], load torque [N m]). The distinct input speeds are sorted, and
        the test split takes the fastest ones, as many as make closest to
        ``fractions[2]`` of the distinct conditions (at least one speed
        when that share is > 0 and more than one speed exists); val the
        next band down, likewise ``fractions[1]``; train the rest, which
        always keeps the slowest speed. Every test speed is above every val
        speed, above every train speed: test conditions are outside the
        training range. All the torques of a speed go to one split, so no
        condition is in two splits. With too few distinct speeds, val (then
        test) is empty.
    stratify : bool
        Stratify ``by="record"`` and ``by="unit"`` by class id.
    test_above_rpm : float, optional
        ``by="operating"`` only: an explicit threshold [rpm]; test holds the
        records with input speed > it.
    folds, fold : int, optional
        ``by="unit"`` only: the units are dealt, as above (largest first, each to the
        part it balances best, records and classes), into ``folds`` parts of about
        ``1 / folds`` of the records each, and fold ``fold`` (``0 <= fold < folds``)
        tests its part's units; the other units are split between train and val in the
        shares ``fractions[0] : fractions[1]`` (``fractions[2]`` is not used). Every
        unit is in exactly one fold's test, so the folds' test units are disjoint and
        together every unit, and their spread over folds includes the spread from unit
        to unit. Without ``folds`` the test units depend on ``seed`` only through ties
        of equal size.
    val_above_rpm : float, optional
        ``by="operating"`` only: val holds the records with input speed
        > it and not in test. When not given, the val band is chosen from
        ``fractions`` among the speeds left after test.

    Returns
    -------
    dict
        ``"train"``, ``"val"``, ``"test"``: sorted int64 arrays of global
        record ids (the row, for one file; see the module docstring),
        disjoint and together covering every record.

    Raises
    ------
    ValueError
        For bad fractions, an unknown ``by``, thresholds with
        ``by="record"``, or ``val_above_rpm >= test_above_rpm``; and for the
        files (see :func:`read_table`).
    FileNotFoundError
        If a file does not exist.
    """
    frac = _check_fractions(fractions)
    if by not in SPLIT_BY:
        raise ValueError(f"by = {by!r}: accepted one of {SPLIT_BY}")
    for name, value in (("test_above_rpm", test_above_rpm), ("val_above_rpm", val_above_rpm)):
        if value is None:
            continue
        if by != "operating":
            raise ValueError(f"{name} = {value!r} applies only to by='operating'")
        if not np.isfinite(value):
            raise ValueError(f"{name} = {value!r}: accepted a finite speed [rpm]")
    if test_above_rpm is not None and val_above_rpm is not None \
            and not val_above_rpm < test_above_rpm:
        raise ValueError(f"val_above_rpm = {val_above_rpm!r}: accepted < test_above_rpm = "
                         f"{test_above_rpm!r}")
    if folds is not None:
        if by != "unit":
            raise ValueError(f"folds = {folds!r} applies only to by='unit'")
        if isinstance(folds, bool) or not isinstance(folds, (int, np.integer)) \
                or isinstance(fold, bool) or not isinstance(fold, (int, np.integer)) \
                or not 0 <= fold < folds:
            raise ValueError(f"fold = {fold!r} of folds = {folds!r}: accepted integers "
                             "0 <= fold < folds")
    table = read_table(path_or_paths)
    if folds is not None:
        return _unit_fold(table, frac, seed, stratify, int(folds), int(fold))
    if by == "record":
        rng = np.random.default_rng(np.random.SeedSequence(seed))
        return _split_by_record(table, frac, rng, stratify)
    if by == "unit":
        rng = np.random.default_rng(np.random.SeedSequence(seed))
        return _split_by_unit(table, frac, rng, stratify)
    return _split_by_operating(table, frac, test_above_rpm, val_above_rpm)


def extra_training_records(paths, extra_paths, splits: dict) -> np.ndarray:
    """The records of ``extra_paths`` a split may train on: global ids in the files
    ``paths + extra_paths`` concatenated (after every record of ``paths``), all but those
    of a unit the split validates or tests on (``splits["val"]``, ``splits["test"]``, ids
    into ``paths``), so that no gearbox is on two sides, and but those whose input speed
    or load lies outside the range the training split (``splits["train"]``) holds, so
    that a split by operating condition trains on no speed it validates or tests at.
    Records of other gearboxes (another unit population: another ``dataset.seed``) at
    the training split's conditions all train.
    """
    paths = [Path(p) for p in ([paths] if isinstance(paths, (str, Path)) else paths)]
    n_first = read_table(paths, scan_samples=False).n_records
    table = read_table([*paths, *(Path(p) for p in extra_paths)], scan_samples=False)
    # ids into paths are the same in the concatenation, and a unit's group spans its files
    held = table.unit_group[np.concatenate([splits["val"], splits["test"]]).astype(np.int64)]
    candidates = np.arange(n_first, table.n_records, dtype=np.int64)
    keep = ~np.isin(table.unit_group[candidates], held)
    train = np.asarray(splits["train"], dtype=np.int64)
    for trained in (table.input_speed_rpm, table.load_torque):
        keep &= (trained[candidates] >= trained[train].min()) & (
            trained[candidates] <= trained[train].max())
    return candidates[keep]


def subsample_train(path_or_paths, train, *, records: int | None = None,
                    units: int | None = None, seed: int = 0) -> np.ndarray:
    """A part of a training split, for a learning curve: fewer units, fewer records.

    Parameters
    ----------
    path_or_paths : path or sequence of paths
        The files ``train``'s global record ids index (as :func:`split_records`').
    train : array of int
        The training split's record ids.
    records : int, optional
        Keep this many of them (1 <= records <= those left after ``units``), drawn at
        random.
    units : int, optional
        First keep the records of this many of the split's units (1 <= units <= its
        units), drawn at random; a file of no units counts each record as one.
    seed : int
        The draws' seed; the same seed keeps the same part, and a smaller part of the
        same seed is a subset of a larger one (both draw from one permutation).

    Returns
    -------
    numpy.ndarray
        The kept record ids, sorted.

    Raises
    ------
    ValueError
        If ``records`` or ``units`` is outside its range (the message names it).
    """
    kept = np.sort(np.asarray(train, dtype=np.int64))
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x5EB]))
    if units is not None:
        groups = read_table(path_or_paths).unit_group[kept]
        present = np.unique(groups)
        if isinstance(units, bool) or not isinstance(units, (int, np.integer)) \
                or not 1 <= units <= present.size:
            raise ValueError(f"train_units = {units!r}: accepted an integer 1 <= train_units "
                             f"<= {present.size} (the training split's units)")
        chosen = rng.permutation(present)[:units]
        kept = kept[np.isin(groups, chosen)]
    if records is not None:
        if isinstance(records, bool) or not isinstance(records, (int, np.integer)) \
                or not 1 <= records <= kept.size:
            raise ValueError(f"train_records = {records!r}: accepted an integer 1 <= "
                             f"train_records <= {kept.size} (the training records"
                             f"{' of those units' if units is not None else ''})")
        kept = np.sort(rng.permutation(kept)[:records])
    return kept


def refuse_self_referencing_file(path, block: int = 256) -> None:
    """Refuse a dataset file in which a record's healthy reference is an exact copy of a
    record (:func:`refuse_shared_references` over the whole file, ``block`` rows in memory
    at a time): a benchmark on it would hand a method the record it is tested on.

    Raises
    ------
    ValueError
        Naming the file and the records whose copy is among its references.
    """
    import h5py

    with h5py.File(path, "r") as f:
        if "references" not in f:
            return
        held = set()
        for at in range(0, f["references"].shape[0], block):
            held.update(_row_digests(f["references"][at:at + block]))
        index = f["records/index"][:]
        shared = []
        for at in range(0, f["signals"].shape[0], block):
            digests = _row_digests(f["signals"][at:at + block])
            shared += [int(index[at + k]) for k, d in enumerate(digests) if d in held]
    if shared:
        raise ValueError(f"{path}: {_shared_message(shared)}")


def _row_digests(array) -> list[bytes]:
    """A 16-byte blake2b digest of each row's bytes."""
    import hashlib

    array = np.ascontiguousarray(array)
    return [hashlib.blake2b(row.tobytes(), digest_size=16).digest() for row in array]


def _shared_message(ids, what: str = "record") -> str:
    shown = ", ".join(str(int(i)) for i in ids[:10])
    return (f"{len(ids)} {what}(s) ({shown}{', ...' if len(ids) > 10 else ''}) are exact "
            "copies of a healthy reference a method may use: accepted references with "
            "randomness of their own (schema-2 files made with dataset.reference and random "
            "effects), never a test record")


def refuse_shared_references(references, signals, rows=None) -> None:
    """Refuse healthy references that are copies of records a method is tested on.

    A benchmark's healthy reference must be the unit's own healthy run at the record's
    condition with randomness of its own (schema 2's ``references``). On the ideal model
    a healthy record and its reference are the same run: a method handed it would
    subtract the test record from itself. Rows are compared bit for bit (a hash of each
    row's bytes), so the check costs one pass over both arrays.

    Parameters
    ----------
    references : array_like
        (n_refs, n_samples) the references a method may use.
    signals : array_like
        (n, n_samples) the records it is tested on.
    rows : array_like of int, optional
        The record ids of ``signals``, for the message (their positions if None).

    Raises
    ------
    ValueError
        Naming the test records whose exact copy is among the references.
    """
    held = set(_row_digests(references))
    shared = [k for k, d in enumerate(_row_digests(signals)) if d in held]
    if shared:
        ids = np.arange(len(signals)) if rows is None else np.asarray(rows)
        raise ValueError(_shared_message([ids[k] for k in shared], "test record"))
