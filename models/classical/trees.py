"""The strong classical baseline: gradient-boosted trees on the fault families' line levels.

The question a reviewer asks first of a CNN is whether trees on good features
do as well. Each record is described by the levels [dB over the local
background] of each planet-bearing component's family (inner race, outer race,
balls): the first harmonics and their strongest modulation sideband in the
envelope spectrum and the power spectrum of the IAS fluctuation, and in its
order spectrum (angular resampling on the carrier's angle, so that a line stays
on its order when the speed wanders); the excess line power of each family; the
kurtosis and crest factor of the fluctuation. At their strongest (the schema-2.1
benchmark's settings) they also read the lines of every waviness order the dataset
draws (:func:`waviness_lines`), look for each line within the band a slip spreads it
over (``slip``), and read what the CNN's scalars tell it (``scalars``). With the
healthy reference of each record (a schema-2 file stores one: the same unit at the
same condition, healthy), the same features of the reference are subtracted from the record's
(record minus reference, in dB), so that what differs between gearboxes cancels
and what the faults add remains; both the record's features and these changes
are fed to the trees.

Each fault kind gets a scikit-learn ``HistGradientBoostingClassifier`` on the
whole feature vector (a kind of one part is told from the other part's kinds by
the other families' lines too) with balanced class weights, and a presence
threshold (:func:`models.base.best_threshold`) set on out-of-fold scores of the
training split, whole units held out where the records carry them: boosted trees
fit their own training records almost perfectly, so a threshold set on those scores
would be set on no information at all.
Contributions: a ``HistGradientBoostingRegressor`` per kind, trained on the
records of the training split that hold that kind among others, predicts the
kind's contribution label; the predictions of the kinds judged present are then
normalized to sum to 1 (:func:`models.base.normalize_contributions`). Records
with one kind need no estimate (its share is 1), so they are left out of the
regressors' training. :meth:`TreeDiagnoser.tune` picks the hyperparameters by
the exact match of the compound type on a validation split.
"""

from __future__ import annotations

import itertools

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin

import sim
from sim import FAULT_KINDS

from ..base import (
    Diagnosis,
    Records,
    best_threshold,
    check_criterion,
    check_labels,
    normalize_contributions,
)
from .tree_features import (  # noqa: F401  (the features' names, as before the split)
    POWER_FLOOR,
    family_orders,
    order_features,
    record_features,
    samples_per_rev,
    scalar_features,
    spectrum_waviness,
    waviness_groups,
    waviness_levels,
    waviness_levels_rows,
    waviness_lines,
)

TUNABLE = ("max_iter", "learning_rate", "max_leaf_nodes", "min_samples_leaf",
           "l2_regularization")
"""The hyperparameters :meth:`TreeDiagnoser.tune` may search."""

DEFAULT_GRID = {"max_iter": (100, 300), "learning_rate": (0.03, 0.1),
                "max_leaf_nodes": (7, 31)}
""":meth:`TreeDiagnoser.tune`'s default grid: 8 candidates, from the smallest model up."""


FEATURE_CACHE_BYTES = 2**30
"""What :meth:`TreeDiagnoser.features` keeps of the feature matrices it computed [bytes]:
a benchmark split's every SNR (7,000 fit records: 22 MB a matrix of the line levels,
58 MB of the spectrum trees')."""


def _records_digest(records: Records) -> str:
    """A digest of everything of ``records`` a feature reads: its signals, references,
    operating conditions and sampling rate, with their shapes and types."""
    import hashlib

    h = hashlib.blake2b(digest_size=20)
    h.update(repr(float(records.fs)).encode())
    for a in (records.signals, records.references, records.operating):
        if a is None:
            h.update(b"none")
            continue
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.view(np.uint8).reshape(-1))
    return h.hexdigest()


def _threads(threads):
    """A context that holds the trees' OpenMP threads to ``threads`` (None: the default)."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(threads, user_api="openmp")


def _staged_scores(model, x: np.ndarray) -> np.ndarray:
    """A fitted :meth:`TreeDiagnoser._classifier`'s presence scores of ``x`` after each of
    its trees, (n, trees): column ``m - 1`` is what a fit of ``m`` trees scores (the same
    sum of the same trees' values, in the same order)."""
    binned = model[:-1].transform(x)
    return np.column_stack([p[:, 1] for p in model[-1].staged_predict_proba(binned)])


class QuantileBins(TransformerMixin, BaseEstimator):
    """Each feature replaced by the index of its quantile bin on the training records.

    What ``HistGradientBoosting*`` does itself before growing trees, done here
    without sample weights: given weights (and balanced class weights are
    weights), scikit-learn (1.9) finds each bin edge with its own call of a
    weighted percentile, some 40 000 calls for 170 features, about 6 s of a 6.5 s
    fit of 700 records (measured on a busy 2-core machine); with these
    unweighted bins a fit takes 0.35 s. A tree reads only the order of a
    feature's values, so nothing but the placement of the edges changes.

    Parameters
    ----------
    max_bins : int
        At most this many bins per feature (HistGradientBoosting's own default).
    """

    def __init__(self, max_bins: int = 255):
        self.max_bins = max_bins

    def fit(self, x: np.ndarray, y=None) -> QuantileBins:
        q = np.linspace(0.0, 1.0, self.max_bins + 1)[1:-1]
        x = np.asarray(x, float)
        # Every column's quantiles in one call (the same numbers as a call per column, a
        # tenth of the time on a tree fit's 400 columns); a feature not known for some
        # records (NaN) is binned on the others.
        unknown = np.isnan(x).any(axis=0)
        edges = np.quantile(x, q, axis=0)
        if unknown.any():
            edges[:, unknown] = np.nanquantile(x[:, unknown], q, axis=0)
        self.edges_ = [np.unique(e) for e in edges.T]
        return self

    def transform(self, x: np.ndarray) -> np.ndarray:
        # bin i holds edges[i - 1] < value <= edges[i], as scikit-learn's binning; NaN
        # stays NaN, which the trees send down a branch of its own
        return np.column_stack([np.where(np.isnan(col), np.nan,
                                         np.searchsorted(e, col, side="left"))
                                for e, col in zip(self.edges_, np.asarray(x, float).T,
                                                  strict=True)])


class TreeDiagnoser:
    """Gradient-boosted trees on the fault families' line levels (module docstring).

    Parameters
    ----------
    case : sim.Case
        Gearbox and bearing of the records (its operating point is not used).
    harmonics : int
        Harmonics of each family read, in every spectrum.
    max_iter, learning_rate, max_leaf_nodes, min_samples_leaf, l2_regularization
        Those of every ``HistGradientBoostingClassifier`` and
        ``HistGradientBoostingRegressor`` (no early stopping: the number of trees
        is ``max_iter``, whatever the size of the split; :meth:`tune` picks it).
    threshold : {"f1", "accuracy"}
        What each kind's threshold maximises on the out-of-fold scores of the
        training split (:func:`models.base.best_threshold`).
    reference : bool
        Add the changes of every feature from the record's healthy reference
        (``records.references``, required then); False: the record alone.
    folds : int
        Folds of the out-of-fold scores the thresholds are set on (fewer where a
        kind has fewer records of one class; with a single one, the training
        fit's own scores). Where the records carry their units
        (``records.units``, at least ``folds`` of them), each fold holds out whole
        units (scikit-learn's ``StratifiedGroupKFold``): a threshold is then set on
        scores of gearboxes the trees did not see, as the benchmark's test units are.
    slip : float
        Each line is looked for within this fraction of its frequency, its power
        summed over that band (:func:`models.classical.envelope.line_window`): the
        band a slip of the cage and the balls spreads a line over. 0: +-1 bin, the
        peak's power.
    orders : sequence of int
        Waviness orders whose lines are read besides the fault families'
        (:func:`waviness_lines`): those the dataset draws. Empty: none.
    min_line_hz : float or None
        Waviness lines below this frequency [Hz] at a record's speed are not read.
        None: 4 times the gearbox's speed-control bandwidth, the cut of the
        benchmark's vibration noise axis, below which the speed loop's wander lies.
    scalars : bool
        Read also the mean speed, the log rms and the load torque
        (:func:`record_features`), what the CNN's scalars tell it.
    random_state : int
        Seed of the trees and of the folds: the same seed, the same diagnosis.
    threads : int or None
        OpenMP threads of the trees (threadpoolctl). 1 by default: on splits of
        a few thousand records one thread is fast, and on a busy machine more
        threads than free cores slow a fit tenfold or more (measured, fitting 32
        records on a busy 2-core machine: 2 s on one thread, 20 to 170 s on
        every core); None: OpenMP's default, every core.
    """

    def __init__(self, case: sim.Case, harmonics: int = 5, max_iter: int = 200,
                 learning_rate: float = 0.05, max_leaf_nodes: int = 15,
                 min_samples_leaf: int = 10, l2_regularization: float = 0.0,
                 threshold: str = "f1", reference: bool = True, folds: int = 4,
                 random_state: int = 0, threads: int | None = 1, slip: float = 0.0,
                 orders=(), min_line_hz: float | None = None, scalars: bool = False):
        check_criterion(threshold)
        self.case = case
        self.harmonics = harmonics
        self.max_iter = max_iter
        self.learning_rate = learning_rate
        self.max_leaf_nodes = max_leaf_nodes
        self.min_samples_leaf = min_samples_leaf
        self.l2_regularization = l2_regularization
        self.threshold = threshold
        self.reference = reference
        self.folds = folds
        self.random_state = random_state
        self.threads = threads
        if not (isinstance(slip, (int, float)) and 0 <= slip < 0.5):
            raise ValueError(f"slip = {slip!r}: accepted a fraction in [0, 0.5)")
        self.slip = float(slip)
        self.orders = tuple(int(o) for o in orders)
        if any(o < 1 for o in self.orders):
            raise ValueError(f"orders = {list(orders)}: accepted waviness orders >= 1")
        if min_line_hz is not None and not min_line_hz >= 0:
            raise ValueError(f"min_line_hz = {min_line_hz!r}: accepted a frequency >= 0 Hz "
                             "or None")
        self.min_line_hz = (4.0 * case.gearbox.speed_control_bandwidth
                            if min_line_hz is None else float(min_line_hz))
        self.scalars = bool(scalars)
        self.feature_cache_bytes = FEATURE_CACHE_BYTES
        self._feature_cache: dict = {}
        self.row_store = None
        """A :class:`models.classical.row_store.RowStore` that keeps each record's
        features on disk for the next run over the same records, or None."""

    def features(self, records: Records) -> np.ndarray:
        """The feature matrix of records (the columns of ``feature_names_``), computed
        once for the same records read the same way.

        :meth:`_features` of ``records``, kept (up to :attr:`feature_cache_bytes`,
        the least recently read dropped first) under a digest of what they are made of
        (:func:`_records_digest`) and of the settings they are read with: the same
        records asked for again (a benchmark's fit records at the SNR the trees were
        tuned at) are not read twice. With :attr:`row_store`, each record's row is read
        from it where another run stored it (a benchmark's other folds). A copy is
        returned each time.
        """
        key = (_records_digest(records), repr(self._feature_settings()))
        hit = self._feature_cache.pop(key, None)
        if hit is None and self.row_store is None:
            hit = (self._features(records), list(self.feature_names_))
        elif hit is None:  # each record's row read from the store, or computed and stored
            def compute(some):
                return self._features(some), {"names": list(self.feature_names_)}

            x, meta = self.row_store.read(key[1], records, compute)
            hit = (x, list(meta["names"]))
        self._feature_cache[key] = hit  # the most recent last
        while (sum(x.nbytes for x, _ in self._feature_cache.values())
               > self.feature_cache_bytes and self._feature_cache):
            self._feature_cache.pop(next(iter(self._feature_cache)))
        self.feature_names_ = list(hit[1])
        return hit[0].copy()

    def _feature_settings(self) -> tuple:
        """Everything but the records that :meth:`_features` reads."""
        return (type(self).__name__, self.case.to_dict(), self.harmonics, self.slip,
                self.orders, self.min_line_hz, self.scalars, self.reference)

    def _features(self, records: Records) -> np.ndarray:
        """The feature matrix of records: :func:`record_features`, and with ``reference``
        the record's minus its reference's (the columns of ``feature_names_``).

        Raises
        ------
        ValueError
            ``reference=True`` and records without references.
        """
        if self.reference and records.references is None:
            raise ValueError(
                "TreeDiagnoser(reference=True) needs records.references, each record's "
                "healthy reference IAS [rad/s]: Records(..., references=...), or "
                "Records.from_arrays of datasets.store.load_arrays(path, rows, "
                "references=True) on a file made with dataset.reference=true; or pass "
                "reference=False to use the record alone")
        settings = dict(harmonics=self.harmonics, slip=self.slip, orders=self.orders,
                        min_hz=self.min_line_hz, scalars=self.scalars)
        x, names = record_features(records, self.case, **settings)
        if self.reference:
            # the reference at the record's condition: its load is the record's
            x_ref, _ = record_features(Records(records.references, records.fs,
                                               records.operating), self.case, **settings)
            # Every feature is in dB but the kurtosis: a plain difference is the change
            # in dB (a ratio of powers) or in kurtosis.
            x = np.hstack([x, x - x_ref])
            names = names + [f"change of {name}" for name in names]
        self.feature_names_ = names
        return x

    def _units(self, records: Records):
        """The records' units where there are enough to hold whole ones out, else None."""
        units = records.units
        if units is None or len(np.unique(units)) < 2:
            return None
        return units

    def _params(self) -> dict:
        return {name: getattr(self, name) for name in TUNABLE}

    def _fit_matrix(self, x: np.ndarray, kinds: np.ndarray, contributions: np.ndarray,
                    units=None):
        with _threads(self.threads):
            return self._fit_trees(x, kinds, contributions, units)

    def _classifier(self):
        """One kind's presence model, unfitted: :class:`QuantileBins`, then the trees."""
        from sklearn.ensemble import HistGradientBoostingClassifier
        from sklearn.pipeline import make_pipeline

        if not (isinstance(self.folds, int) and self.folds >= 2):
            raise ValueError(f"folds = {self.folds!r}: accepted an integer >= 2")
        return make_pipeline(QuantileBins(), HistGradientBoostingClassifier(
            class_weight="balanced", early_stopping=False, random_state=self.random_state,
            **self._params()))

    def _folds(self, truth: np.ndarray, units):
        """The out-of-fold split of one kind's labels: whole units held out where
        ``units`` are given and enough, else records (at most ``folds``; None: fewer
        than 2 records of a class)."""
        from sklearn.model_selection import StratifiedGroupKFold, StratifiedKFold

        folds = min(self.folds, int(truth.sum()), int((~truth).sum()))
        if units is not None:
            folds = min(folds, len(np.unique(units[truth])), len(np.unique(units[~truth])))
            if folds >= 2:
                return StratifiedGroupKFold(folds, shuffle=True,
                                            random_state=self.random_state)
            return None
        if folds < 2:
            return None
        return StratifiedKFold(folds, shuffle=True, random_state=self.random_state)

    def _fit_trees(self, x: np.ndarray, kinds: np.ndarray, contributions: np.ndarray,
                   units=None):
        from sklearn.base import clone
        from sklearn.ensemble import HistGradientBoostingRegressor
        from sklearn.model_selection import cross_val_predict

        model = self._classifier()  # refuses bad folds before any fit
        params = dict(self._params(), early_stopping=False, random_state=self.random_state)
        self.classifiers_, self.regressors_ = [], []
        self.thresholds_ = np.zeros(len(FAULT_KINDS))
        labelled = contributions.sum(axis=1) > 0  # records with a contribution label
        compound = kinds.sum(axis=1) >= 2
        for k in range(len(FAULT_KINDS)):
            truth = kinds[:, k]
            if truth.all() or not truth.any():
                self.classifiers_.append(float(truth.all()))  # a constant answer
                self.thresholds_[k] = 0.5
            else:
                model = clone(model)
                cv = self._folds(truth, units)
                if cv is not None:
                    oof = cross_val_predict(clone(model), x, truth, cv=cv, groups=units,
                                            method="predict_proba")[:, 1]
                model.fit(x, truth)
                if cv is None:  # a single record (or unit) of one class: nothing to hold out
                    oof = model.predict_proba(x)[:, 1]
                self.classifiers_.append(model)
                self.thresholds_[k] = best_threshold(oof, truth, self.threshold)
            rows = truth & compound & labelled
            if rows.sum() >= 2:
                self.regressors_.append(HistGradientBoostingRegressor(**params).fit(
                    x[rows], contributions[rows, k]))
            else:  # no compound to learn a share from: equal shares of the kinds present
                self.regressors_.append(None)
        return self

    def _predict_matrix(self, x: np.ndarray) -> Diagnosis:
        with _threads(self.threads):
            return self._predict_trees(x)

    def _predict_trees(self, x: np.ndarray) -> Diagnosis:
        n = x.shape[0]
        scores = np.column_stack([
            np.full(n, m) if isinstance(m, float) else m.predict_proba(x)[:, 1]
            for m in self.classifiers_])
        present = scores > self.thresholds_
        weights = np.column_stack([np.ones(n) if r is None else r.predict(x)
                                   for r in self.regressors_])
        return Diagnosis(kinds=present, scores=scores,
                         contributions=normalize_contributions(weights, present))

    def fit(self, records: Records, labels: dict) -> TreeDiagnoser:
        """Learn each kind's trees, threshold and contribution regressor on a training split.

        Parameters
        ----------
        records : Records
            The training records (with ``references`` where ``reference=True``).
        labels : dict
            ``kinds`` (n, 6) and optionally ``contributions`` (n, 6).
        """
        kinds, contributions = check_labels(records, labels)
        return self._fit_matrix(self.features(records), kinds, contributions,
                                self._units(records))

    def predict(self, records: Records) -> Diagnosis:
        """Kinds, scores in [0, 1] and contributions of records (:class:`Diagnosis`)."""
        return self._predict_matrix(self.features(records))

    def tune(self, records_train: Records, labels_train: dict, records_val: Records,
             labels_val: dict, grid: dict | None = None, refit: bool = True) -> TreeDiagnoser:
        """Pick the hyperparameters by the compound type's exact match on a validation split.

        Every combination of ``grid`` is fitted on the training split (thresholds
        on its out-of-fold scores, as :meth:`fit`) and scored on the validation
        split: the share of records whose six kinds are all right. The first best
        (the grid's order, smallest model first by default) is kept. The features
        are computed once per split, so a candidate costs only its trees; and the
        candidates that differ in ``max_iter`` alone share their trees
        (:func:`staged_kinds`): without early stopping, the first 100 trees of a
        300-tree fit are the 100-tree fit's, so one fit of the most trees scores
        every ``max_iter`` of the grid, each exactly as a fit of its own would.

        Parameters
        ----------
        grid : dict, optional
            Hyperparameter (of :data:`TUNABLE`) -> values; the others stay as
            constructed. Default :data:`DEFAULT_GRID`.
        refit : bool
            Fit the chosen hyperparameters on ``records_train`` at the end (the
            default). False leaves the trees unfitted, for a caller that fits them
            itself next (``benchmarks/diagnosis.py`` fits them again at every SNR).

        Returns
        -------
        TreeDiagnoser
            self, with the chosen hyperparameters set, ``best_params_``,
            ``tuning_`` (each candidate's ``params`` and ``exact_match``), fitted
            on ``records_train`` (with ``refit``): refit on training and validation
            together with :meth:`fit` to use both.
        """
        grid = DEFAULT_GRID if grid is None else grid
        unknown = sorted(set(grid) - set(TUNABLE))
        if unknown or not grid or not all(len(v) for v in grid.values()):
            raise ValueError(f"grid {grid!r}: accepted a dict of non-empty value lists, "
                             f"keys among {TUNABLE}" + (f" (not {unknown})" if unknown else ""))
        kinds, contributions = check_labels(records_train, labels_train)
        truth, _ = check_labels(records_val, labels_val)
        x_train, x_val = self.features(records_train), self.features(records_val)
        units = self._units(records_train)
        candidates = [dict(zip(grid, values, strict=True))
                      for values in itertools.product(*grid.values())]
        # Candidates alike but for max_iter: one fit of the most trees each.
        shared: dict[tuple, list[int]] = {}
        for c, params in enumerate(candidates):
            rest = tuple((k, v) for k, v in params.items() if k != "max_iter")
            shared.setdefault(rest, []).append(c)
        exact = [0.0] * len(candidates)
        for rest, members in shared.items():
            for name, value in rest:
                setattr(self, name, value)
            stages = [candidates[c].get("max_iter", self.max_iter) for c in members]
            self.max_iter = max(stages)
            with _threads(self.threads):
                kinds_val = self._staged_kinds(x_train, kinds, units, x_val, stages)
            for c, predicted in zip(members, kinds_val, strict=True):
                exact[c] = float(np.mean(np.all(predicted == truth, axis=1)))
        self.tuning_ = [{"params": params, "exact_match": e}
                        for params, e in zip(candidates, exact, strict=True)]
        best = max(self.tuning_, key=lambda t: t["exact_match"])  # the first of the best
        self.best_params_ = dict(best["params"])
        for name, value in self.best_params_.items():
            setattr(self, name, value)
        if refit:
            return self._fit_matrix(x_train, kinds, contributions, units)
        return self

    def _staged_kinds(self, x: np.ndarray, kinds: np.ndarray, units, x_val: np.ndarray,
                      stages) -> list[np.ndarray]:
        """The kinds :meth:`_fit_trees` then :meth:`_predict_trees` give ``x_val`` with
        ``max_iter`` at each of ``stages`` (<= ``self.max_iter``), from one fit of
        ``self.max_iter`` trees per model: each stage's out-of-fold scores, thresholds
        and validation scores are those of the first ``stage`` trees
        (``staged_predict_proba``), which a fit of ``stage`` trees grows alike. The
        contribution regressors, which decide no kind, are not fitted."""
        from sklearn.base import clone
        from sklearn.model_selection import cross_validate

        stages = [int(s) for s in stages]
        out = [np.zeros((x_val.shape[0], len(FAULT_KINDS)), bool) for _ in stages]
        for k in range(len(FAULT_KINDS)):
            truth = kinds[:, k]
            if truth.all() or not truth.any():  # a constant answer, as _fit_trees gives
                for kinds_val in out:
                    kinds_val[:, k] = float(truth.all()) > 0.5
                continue
            model = self._classifier()
            cv = self._folds(truth, units)
            if cv is not None:  # as cross_val_predict, every stage of each fold's trees
                folds = cross_validate(clone(model), x, truth, groups=units, cv=cv,
                                       return_estimator=True, return_indices=True,
                                       error_score="raise")
                oof = np.zeros((x.shape[0], self.max_iter))
                for fitted, test in zip(folds["estimator"], folds["indices"]["test"],
                                        strict=True):
                    oof[test] = _staged_scores(fitted, x[test])
            model.fit(x, truth)
            if cv is None:
                oof = _staged_scores(model, x)
            val = _staged_scores(model, x_val)
            for s, stage in enumerate(stages):
                threshold = best_threshold(oof[:, stage - 1], truth, self.threshold)
                out[s][:, k] = val[:, stage - 1] > threshold
        return out
