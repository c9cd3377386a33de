"""Splits by record (stratified), by unit and by operating condition; windows stay in their
split."""

from __future__ import annotations

import numpy as np
import pytest

from datasets.splits import SPLITS, read_table, split_records
from datasets.torch_dataset import IASDataset

FRACTIONS = (0.7, 0.15, 0.15)
# Class sizes from common to a single record: stratification and the train-first rule.
CLASS_SIZES = {0: 60, 1: 40, 6: 21, 8: 9, 52: 3, 2: 2, 33: 1}


@pytest.fixture(scope="module")
def classes_file(synthetic_dataset):
    cid = np.concatenate([np.full(n, c) for c, n in CLASS_SIZES.items()])
    rng = np.random.default_rng(1)
    return synthetic_dataset("classes.h5", rng.permutation(cid), n_samples=64)


@pytest.fixture(scope="module")
def grid_file(synthetic_dataset):
    """Five speeds times three torques, two records per condition (30 records)."""
    rpm, torque = np.meshgrid([600.0, 750.0, 900.0, 1050.0, 1200.0], [20.0, 60.0, 100.0])
    rpm, torque = np.repeat(rpm.ravel(), 2), np.repeat(torque.ravel(), 2)
    return synthetic_dataset("grid.h5", np.arange(rpm.size) % 4, rpm, torque, n_samples=64)


def assert_partition(splits, n):
    assert set(splits) == set(SPLITS)
    for ids in splits.values():
        assert ids.dtype == np.int64 and np.all(np.diff(ids) > 0)
    every = np.concatenate([splits[s] for s in SPLITS])
    assert every.size == n and np.array_equal(np.sort(every), np.arange(n))


def conditions(table, ids):
    return {(table.input_speed_rpm[i], table.load_torque[i]) for i in ids}


def test_record_split_is_a_seeded_partition(classes_file):
    n = sum(CLASS_SIZES.values())
    a = split_records(classes_file, FRACTIONS, seed=3)
    assert_partition(a, n)
    b = split_records(classes_file, FRACTIONS, seed=3)
    c = split_records(classes_file, FRACTIONS, seed=4)
    assert all(np.array_equal(a[s], b[s]) for s in SPLITS)
    assert not all(np.array_equal(a[s], c[s]) for s in SPLITS)


def test_record_split_is_stratified_by_class(classes_file):
    table = read_table(classes_file)
    splits = split_records(classes_file, FRACTIONS, seed=0)
    for cid, size in CLASS_SIZES.items():
        counts = [int(np.sum(table.class_id[splits[s]] == cid)) for s in SPLITS]
        assert sum(counts) == size
        if size * FRACTIONS[0] >= 1:  # in proportion, within one record
            assert all(abs(k - size * f) < 1 for k, f in zip(counts, FRACTIONS, strict=True)), \
                (cid, counts)
        assert counts[0] >= 1  # tiny classes go to train first
    assert np.flatnonzero(table.class_id == 33)[0] in splits["train"]
    # Overall shares close to the fractions (one record per class at most off).
    n = table.n_records
    for s, f in zip(SPLITS, FRACTIONS, strict=True):
        assert abs(splits[s].size - n * f) <= len(CLASS_SIZES)


def test_unstratified_split_hits_the_shares_exactly(classes_file):
    splits = split_records(classes_file, (0.5, 0.25, 0.25), seed=0, stratify=False)
    n = sum(CLASS_SIZES.values())
    assert_partition(splits, n)
    assert [splits[s].size for s in SPLITS] == [68, 34, 34]


def test_ids_are_global_over_several_files(grid_file, classes_file):
    n_grid, n_classes = 30, sum(CLASS_SIZES.values())
    splits = split_records([grid_file, classes_file], FRACTIONS, seed=0)
    assert_partition(splits, n_grid + n_classes)
    table = read_table([grid_file, classes_file])
    assert table.offsets.tolist() == [0, n_grid, n_grid + n_classes]
    file, row = table.locate([0, n_grid - 1, n_grid, n_grid + n_classes - 1])
    assert file.tolist() == [0, 0, 1, 1] and row.tolist() == [0, n_grid - 1, 0, n_classes - 1]


def test_operating_split_puts_the_fastest_conditions_in_test(grid_file):
    table = read_table(grid_file)
    splits = split_records(grid_file, FRACTIONS, by="operating")
    assert_partition(splits, table.n_records)
    rpm = {s: table.input_speed_rpm[splits[s]] for s in SPLITS}
    assert rpm["test"].min() > rpm["val"].max() > rpm["train"].max()
    assert set(rpm["test"]) == {1200.0} and set(rpm["val"]) == {1050.0}
    cond = {s: conditions(table, splits[s]) for s in SPLITS}
    assert not (cond["train"] & cond["val"] or cond["train"] & cond["test"]
                or cond["val"] & cond["test"])
    # The 15 distinct conditions: 3 of them (one speed) is the closest to 15 % of 15.
    assert len(cond["test"]) == 3 and len(cond["train"]) == 9


def test_operating_split_of_the_generated_dataset(tiny_dataset):
    table = read_table(tiny_dataset)
    splits = split_records(tiny_dataset, by="operating")
    assert_partition(splits, 8)
    assert set(table.input_speed_rpm[splits["test"]]) == {1200.0}
    assert set(table.input_speed_rpm[splits["train"]]) == {600.0}
    assert splits["val"].size == 0  # two speeds only: no band is left for val


def test_operating_split_with_explicit_thresholds(grid_file):
    table = read_table(grid_file)
    splits = split_records(grid_file, by="operating", test_above_rpm=950.0,
                           val_above_rpm=700.0)
    assert_partition(splits, table.n_records)
    assert set(table.input_speed_rpm[splits["test"]]) == {1050.0, 1200.0}
    assert set(table.input_speed_rpm[splits["val"]]) == {750.0, 900.0}
    assert set(table.input_speed_rpm[splits["train"]]) == {600.0}
    only_test = split_records(grid_file, by="operating", test_above_rpm=1100.0)
    assert set(table.input_speed_rpm[only_test["test"]]) == {1200.0}
    assert set(table.input_speed_rpm[only_test["val"]]) == {1050.0}


@pytest.mark.parametrize("by", ["record", "unit", "operating"])
def test_windows_never_cross_splits(grid_file, by):
    splits = split_records(grid_file, FRACTIONS, seed=0, by=by)
    seen = {}
    for name, ids in splits.items():
        ds = IASDataset(grid_file, ids, window=16, hop=8)
        assert len(ds) == ids.size * 7
        records = {int(ds[i]["record"]) for i in range(len(ds))}
        assert records == set(ids.tolist())
        assert set(ds.labels(per_item=True)["record"]) == records
        seen[name] = records
    assert not (seen["train"] & seen["val"] or seen["train"] & seen["test"]
                or seen["val"] & seen["test"])


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"fractions": (0.5, 0.5, 0.5)}, "fractions"),
    ({"fractions": (0.7, 0.3)}, "fractions"),
    ({"fractions": (1.2, -0.1, -0.1)}, "fractions"),
    ({"by": "torque"}, "by = 'torque'"),
    ({"test_above_rpm": 900.0}, "test_above_rpm .*by='operating'"),
    ({"by": "operating", "test_above_rpm": float("nan")}, "test_above_rpm"),
    ({"by": "operating", "test_above_rpm": 900.0, "val_above_rpm": 900.0}, "val_above_rpm"),
])
def test_bad_split_arguments_raise(grid_file, kwargs, match):
    with pytest.raises(ValueError, match=match):
        split_records(grid_file, **kwargs)


def test_missing_file_raises(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothere.h5"):
        split_records(tmp_path / "nothere.h5")


# --- by unit ------------------------------------------------------------------------------

N_UNITS = 40


@pytest.fixture(scope="module")
def units_file(synthetic_dataset):
    """300 records on 40 units of 2 to 14 records each, classes drawn independently."""
    rng = np.random.default_rng(5)
    sizes = rng.integers(2, 15, N_UNITS)
    unit = rng.permutation(np.repeat(np.arange(N_UNITS), sizes))[:300]
    cid = rng.choice([0, 1, 6, 8, 52], unit.size, p=[0.3, 0.25, 0.2, 0.15, 0.1])
    return synthetic_dataset("units.h5", cid, n_samples=64, unit=unit, unit_family="fam")


def test_unit_split_keeps_every_unit_whole(units_file):
    table = read_table(units_file)
    splits = split_records(units_file, FRACTIONS, seed=2, by="unit")
    assert_partition(splits, table.n_records)
    sides = [set(table.unit[splits[s]].tolist()) for s in SPLITS]
    assert not (sides[0] & sides[1] or sides[0] & sides[2] or sides[1] & sides[2])
    assert set().union(*sides) == set(table.unit.tolist())
    largest = np.bincount(table.unit).max()
    for name, f in zip(SPLITS, FRACTIONS, strict=True):
        assert abs(splits[name].size - f * table.n_records) <= largest, name


def test_unit_split_is_seeded_and_spreads_the_classes(units_file):
    table = read_table(units_file)
    a, b = (split_records(units_file, FRACTIONS, seed=2, by="unit") for _ in range(2))
    c = split_records(units_file, FRACTIONS, seed=3, by="unit")
    assert all(np.array_equal(a[s], b[s]) for s in SPLITS)
    # another seed tests other gearboxes, not merely other training records
    assert set(table.unit[a["test"]].tolist()) != set(table.unit[c["test"]].tolist())
    plain = split_records(units_file, FRACTIONS, seed=2, by="unit", stratify=False)

    def class_error(splits):
        n_c = np.bincount(table.class_id, minlength=64)
        return sum(np.abs(np.bincount(table.class_id[splits[s]], minlength=64) - n_c * f).sum()
                   for s, f in zip(SPLITS, FRACTIONS, strict=True))

    assert class_error(a) <= class_error(plain)
    for cid in np.unique(table.class_id):  # every class is in every split
        assert all(np.any(table.class_id[a[s]] == cid) for s in SPLITS), cid


@pytest.mark.xfail(strict=True, reason=(
    "datasets.splits._split_by_unit places the units largest first and the seed orders "
    "only units of equal size: where no two units hold as many records, every seed gives "
    "the same split, so the benchmark's seeds 0 and 1 can test the same units (folds are "
    "planned)"))
def test_seeds_0_and_1_test_other_units_of_distinct_sizes(synthetic_dataset):
    """20 units of 3 to 22 records, no two of one size, as a large dataset's units are."""
    rng = np.random.default_rng(7)
    unit = rng.permutation(np.repeat(np.arange(20), np.arange(3, 23)))
    path = synthetic_dataset("distinct_units.h5", rng.choice([0, 1, 6, 8], unit.size),
                             n_samples=16, unit=unit, unit_family="distinct")
    table = read_table(path)
    tested = [set(table.unit[split_records(path, FRACTIONS, seed=s, by="unit")["test"]]
                  .tolist()) for s in (0, 1)]
    assert tested[0] != tested[1]


def test_a_unit_in_two_files_of_one_population_stays_whole(synthetic_dataset):
    """Files of one unit family hold the same gearbox u: its records go to one side."""
    rng = np.random.default_rng(0)
    paths = [synthetic_dataset(f"fam{k}.h5", rng.choice([0, 1, 8], 60), n_samples=64,
                               unit=rng.integers(0, 12, 60), unit_family="one", seed=k)
             for k in range(2)]
    table = read_table(paths)
    assert np.unique(table.unit_group).size == np.unique(table.unit).size
    splits = split_records(paths, FRACTIONS, seed=1, by="unit")
    assert_partition(splits, 120)
    sides = [set(table.unit[splits[s]].tolist()) for s in SPLITS]
    assert not (sides[0] & sides[1] or sides[0] & sides[2] or sides[1] & sides[2])
    other = synthetic_dataset("fam_other.h5", rng.choice([0, 1, 8], 60), n_samples=64,
                              unit=rng.integers(0, 12, 60), unit_family="two")
    mixed = read_table([paths[0], other])  # another population: unit u is another gearbox
    assert np.unique(mixed.unit_group).size == np.unique(mixed.unit[:60]).size \
        + np.unique(mixed.unit[60:]).size


def test_records_without_a_unit_split_as_records(classes_file):
    table = read_table(classes_file)
    assert np.all(table.unit == -1) and np.unique(table.unit_group).size == table.n_records
    splits = split_records(classes_file, FRACTIONS, seed=0, by="unit")
    assert_partition(splits, table.n_records)
    for name, f in zip(SPLITS, FRACTIONS, strict=True):
        assert abs(splits[name].size - f * table.n_records) <= 1, name


def test_a_reference_equal_to_a_test_record_is_refused():
    from datasets.splits import refuse_shared_references

    rng = np.random.default_rng(0)
    signals = rng.standard_normal((5, 64)).astype(np.float32)
    references = rng.standard_normal((5, 64)).astype(np.float32)
    refuse_shared_references(references, signals)  # independent: accepted
    nudged = signals.copy()
    nudged[3, 7] = np.nextafter(nudged[3, 7], np.float32(np.inf))
    refuse_shared_references(nudged[[3]], signals[[3]])  # one ulp apart: another run
    leaked = references.copy()
    leaked[1] = signals[3]
    with pytest.raises(ValueError, match=r"1 test record\(s\) \(103\) are exact copies"):
        refuse_shared_references(leaked, signals, rows=np.arange(100, 105))


# --- folds over units (issue 38) ------------------------------------------------------------

def _distinct_units(synthetic_dataset, name="folds_units.h5"):
    """20 units of 3 to 22 records, no two of one size, as a large dataset's units are."""
    rng = np.random.default_rng(7)
    unit = rng.permutation(np.repeat(np.arange(20), np.arange(3, 23)))
    return synthetic_dataset(name, rng.choice([0, 1, 6, 8], unit.size), n_samples=16,
                             unit=unit, unit_family="distinct")


def test_the_folds_test_every_unit_once_and_split_the_rest_whole(synthetic_dataset):
    path = _distinct_units(synthetic_dataset)
    table = read_table(path)
    folds = [split_records(path, (0.8, 0.1, 0.1), seed=3, by="unit", folds=5, fold=k)
             for k in range(5)]
    tested = [set(table.unit[f["test"]].tolist()) for f in folds]
    assert all(a.isdisjoint(b) for i, a in enumerate(tested) for b in tested[i + 1:])
    assert set().union(*tested) == set(range(20))  # every unit tested exactly once
    n = table.n_records
    for f in folds:
        assert_partition(f, n)
        sides = [set(table.unit[f[name]].tolist()) for name in SPLITS]
        assert all(a.isdisjoint(b) for i, a in enumerate(sides) for b in sides[i + 1:])
        assert abs(f["test"].size - n / 5) <= 22  # within one unit's size of a fifth
        rest = n - f["test"].size
        assert abs(f["val"].size - rest / 9) <= 22  # val : train = 0.1 : 0.8
    # the same fold again: the same split; another seed deals the units otherwise
    again = split_records(path, (0.8, 0.1, 0.1), seed=3, by="unit", folds=5, fold=2)
    assert all(np.array_equal(again[k], folds[2][k]) for k in SPLITS)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"by": "record", "folds": 5}, "folds = 5 applies only to by='unit'"),
    ({"by": "unit", "folds": 5, "fold": 5}, "fold = 5 of folds = 5: accepted integers"),
    ({"by": "unit", "folds": 5, "fold": -1}, "fold = -1 of folds = 5"),
    ({"by": "unit", "folds": 21}, r"folds = 21: accepted 2 <= folds <= the 20 units"),
    ({"by": "unit", "folds": 1}, r"folds = 1: accepted 2 <= folds"),
])
def test_bad_folds_are_refused(synthetic_dataset, kwargs, match):
    path = _distinct_units(synthetic_dataset, "folds_bad.h5")
    with pytest.raises(ValueError, match=match):
        split_records(path, (0.8, 0.1, 0.1), **kwargs)


# --- a learning curve's parts of a training split -----------------------------------------

def test_a_learning_curve_s_parts_nest_and_keep_whole_units(units_file):
    """Fewer records are a seeded subset of more; fewer units keep every record of the
    units they keep and of no other; out-of-range sizes are refused naming the field."""
    from datasets.splits import subsample_train

    table = read_table(units_file)
    train = split_records(units_file, FRACTIONS, seed=2, by="unit")["train"]
    small, large = (subsample_train(units_file, train, records=n, seed=7) for n in (40, 120))
    assert small.size == 40 and large.size == 120
    assert set(small) <= set(large) <= set(train)
    np.testing.assert_array_equal(small, subsample_train(units_file, train, records=40,
                                                         seed=7))
    assert not np.array_equal(small, subsample_train(units_file, train, records=40, seed=8))
    part = subsample_train(units_file, train, units=5, seed=7)
    kept_units = set(table.unit[part].tolist())
    assert len(kept_units) == 5
    np.testing.assert_array_equal(part, train[np.isin(table.unit[train], list(kept_units))])
    fewer = subsample_train(units_file, train, units=5, records=10, seed=7)
    assert fewer.size == 10 and set(fewer) <= set(part)
    n_units = len(set(table.unit[train].tolist()))
    with pytest.raises(ValueError, match=rf"train_units = {n_units + 1}: accepted an integer "
                       rf"1 <= train_units <= {n_units}"):
        subsample_train(units_file, train, units=n_units + 1)
    with pytest.raises(ValueError, match=r"train_records = 0: accepted an integer 1 <= "
                       rf"train_records <= {train.size}"):
        subsample_train(units_file, train, records=0)


def _grid_units(synthetic_dataset, name, family, seed):
    """Five speeds times three torques, 4 records each, on 10 units of one population."""
    rpm, torque = np.meshgrid([600.0, 700.0, 800.0, 1000.0, 1200.0], [20.0, 60.0, 100.0])
    rpm, torque = np.repeat(rpm.ravel(), 4), np.repeat(torque.ravel(), 4)
    rng = np.random.default_rng(seed)
    return synthetic_dataset(name, rng.choice([0, 1, 8], rpm.size), rpm, torque,
                             n_samples=16, unit=rng.integers(0, 10, rpm.size),
                             unit_family=family, seed=seed)


def test_extra_records_train_only_on_other_units_at_the_training_conditions(
        synthetic_dataset):
    """data.extra_train_paths: a file of another unit population joins the training split
    whole where the split is by unit, and only at its training speeds where it is by
    operating condition (trained 600-800 rpm: the extra file's 1000 and 1200 rpm records,
    the speeds it validates and tests at, are left out); a file of the same population
    gives none of the units validated or tested on."""
    from datasets.splits import extra_training_records

    first = _grid_units(synthetic_dataset, "first.h5", "one", 0)
    other = _grid_units(synthetic_dataset, "other.h5", "two", 1)
    same = _grid_units(synthetic_dataset, "same.h5", "one", 2)
    n = read_table(first).n_records
    extra = read_table(other)
    by_unit = split_records(first, FRACTIONS, seed=0, by="unit")
    np.testing.assert_array_equal(extra_training_records(first, [other], by_unit),
                                  n + np.arange(extra.n_records))
    by_speed = split_records(first, (0.6, 0.2, 0.2), by="operating")
    table = read_table(first)
    assert table.input_speed_rpm[by_speed["train"]].max() == 800.0
    assert set(table.input_speed_rpm[by_speed["test"]]) == {1200.0}
    ids = extra_training_records(first, [other], by_speed)
    np.testing.assert_array_equal(ids, n + np.flatnonzero(extra.input_speed_rpm <= 800.0))
    both = read_table([first, same])
    held = set(both.unit_group[np.concatenate([by_unit["val"], by_unit["test"]])].tolist())
    ids = extra_training_records(first, [same], by_unit)
    assert ids.size and not held & set(both.unit_group[ids].tolist())
