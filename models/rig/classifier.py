"""A bearing-condition classifier of accelerometer windows, trained on the simulated rig.

docs/RIG_CLASSIFIER.md is the reference. Each window of a recording becomes a vector
of geometry-normalised features, so one classifier serves every bearing it was trained
on:

1. the window is prewhitened by its cepstrum (:func:`sim.analysis.prewhiten`) and its
   envelope spectrum taken (:func:`sim.analysis.envelope_spectrum`, over ``band``, or
   the whole band where ``band`` is None);
2. for each fault family (inner race, outer race, ball) at the bearing's kinematic
   frequency for the shaft speed given (:class:`sim.bearing_kinematics.BearingKinematics`):
   the strength of its fundamental within +-2 % (:func:`models.classical.line_test.line_strength`,
   dB over the local background) and, at the multiples of where that line was found,
   the levels of its first ``harmonics`` lines and strongest sidebands
   (:func:`models.classical.envelope.family_levels`, dB over the local background);
3. the kurtosis of the prewhitened window and of the raw one.

Every feature is a ratio (dB over a background, a kurtosis): the units, the gain and
the shaft speed drop out. A scikit-learn model (``trees``: gradient-boosted trees,
``logistic``: standardised multinomial logistic regression) maps them to one of
:data:`datasets.rig_records.CLASSES`.

A checkpoint (:meth:`RigClassifier.save`, an ``.npz``) records what its inputs must be:
the bearings it was trained for (their geometry), the range of sampling rates and
shaft speeds, the window length and the band; :meth:`RigClassifier.predict` refuses
anything else with a ValueError naming the field.
"""

from __future__ import annotations

import io
import json
import math
import pickle
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.stats

import sim
from sim import analysis
from sim.bearing_kinematics import BearingKinematics, bearing_kinematics
from sim.parameters import PARTS

from ..classical.envelope import family_levels
from ..classical.line_test import line_strength

CLASSES = ("healthy", "inner", "outer", "ball")
"""Labels, in the order of :meth:`RigClassifier.predict_proba`'s columns (as
:data:`datasets.rig_records.CLASSES`)."""
MODELS = ("trees", "logistic")
FORMAT = "rig_classifier/1"
GEOMETRY = ("n_balls", "ball_diameter", "pitch_diameter", "contact_angle_deg")
"""The bearing fields the features depend on."""
FS_TOLERANCE = 0.05
"""Relative margin around the trained range of sampling rates and speeds accepted."""


def _bearing(bearing) -> tuple[str | None, sim.Bearing]:
    if isinstance(bearing, str):
        return bearing, sim.bearings.named_bearing(bearing).bearing
    if isinstance(bearing, sim.Bearing):
        return None, bearing
    raise ValueError(f"bearing = {bearing!r} is invalid: accepted a name of "
                     "sim.NAMED_BEARINGS or a sim.Bearing")


def geometry(bearing) -> dict:
    """The fields of a bearing (name or :class:`sim.Bearing`) the features depend on."""
    _, b = _bearing(bearing)
    return {k: float(getattr(b, k)) for k in GEOMETRY}


def kinematics(bearing, shaft_hz: float) -> BearingKinematics:
    """Fault frequencies of a bearing with the inner race turning at ``shaft_hz``."""
    g = geometry(bearing)
    return bearing_kinematics(int(g["n_balls"]), g["ball_diameter"], g["pitch_diameter"],
                              g["contact_angle_deg"], inner_hz=shaft_hz, outer_hz=0.0)


def feature_names(harmonics: int) -> list[str]:
    names = []
    for part in PARTS:
        names.append(f"{part}.strength")
        for k in range(1, harmonics + 1):
            names += [f"{part}.h{k}.line", f"{part}.h{k}.sideband"]
    return names + ["kurtosis.prewhitened", "kurtosis.raw"]


def window_features(windows: np.ndarray, fs: float, kin: BearingKinematics, *, band=None,
                    harmonics: int = 4) -> np.ndarray:
    """Features of windows (n, samples) of one signal: (n, len(feature_names)).

    NaN (a background too short to measure) is written as 0 dB.
    """
    windows = np.atleast_2d(np.asarray(windows, dtype=float))
    y = analysis.prewhiten(windows)
    f, p = analysis.envelope_spectrum(y, fs, band)
    out = np.zeros((windows.shape[0], len(feature_names(harmonics))))
    for i in range(windows.shape[0]):
        row = []
        for part in PARTS:
            f0, fm = kin.frequency(part), kin.modulation(part)
            strength, at, _ = line_strength(f, p[i], f0)
            levels, _ = family_levels(f, p[i], at, fm, harmonics)
            row.append(strength)
            row.extend(levels.ravel())
        out[i, :-2] = row
    out[:, -2] = scipy.stats.kurtosis(y, axis=-1)
    out[:, -1] = scipy.stats.kurtosis(windows, axis=-1)
    return np.nan_to_num(out, nan=0.0, posinf=0.0, neginf=0.0)


def cut(x, fs: float, window: float) -> np.ndarray:
    """Non-overlapping windows of ``window`` s from the start (the rest dropped)."""
    n = int(round(window * fs))
    x = np.asarray(x, dtype=float).ravel()
    if x.size < n:
        raise ValueError(f"window = {window:g} s needs {n} samples at fs = {fs:g} Hz: the "
                         f"signal has {x.size} (signal too short for the window)")
    count = x.size // n
    return x[:count * n].reshape(count, n)


@dataclass
class Inputs:
    """What a checkpoint accepts (its ``meta``)."""

    window: float
    band: tuple | None
    harmonics: int
    bearings: dict
    fs_range: tuple
    shaft_hz_range: tuple


class RigClassifier:
    """Window classifier (module docstring).

    Parameters
    ----------
    model : {"trees", "logistic"}
        The scikit-learn model.
    window : float
        Window length [s].
    band : (float, float) or None
        Demodulation band of the prewhitened window [Hz]; None: the whole band.
    harmonics : int
        Harmonics per family in the features.
    seed : int
        The trees' random state.
    class_weights : sequence of float, optional
        One positive weight per class of :data:`CLASSES`: a window's class is the
        largest of its probabilities times these (:meth:`decide`); None: all 1, the
        most probable class. A weight above 1 on ``healthy`` buys fewer false alarms
        with fewer faults found.
    """

    def __init__(self, model: str = "trees", window: float = 0.5, band=None,
                 harmonics: int = 4, seed: int = 0, class_weights=None):
        if model not in MODELS:
            raise ValueError(f"model = {model!r} is invalid: accepted one of {MODELS}")
        if not (isinstance(window, (int, float)) and window > 0):
            raise ValueError(f"window = {window!r} is invalid: accepted a length > 0 [s]")
        if band is not None:
            lo, hi = (float(v) for v in band)
            if not 0 < lo < hi:
                raise ValueError(f"band = {band!r} is invalid: accepted 0 < low < high [Hz]")
            band = (lo, hi)
        weights = np.ones(len(CLASSES)) if class_weights is None else np.asarray(
            class_weights, dtype=float)
        if weights.shape != (len(CLASSES),) or not np.all(np.isfinite(weights)) \
                or not np.all(weights > 0):
            raise ValueError(f"class_weights = {class_weights!r} is invalid: accepted "
                             f"{len(CLASSES)} finite weights > 0, one per class of {CLASSES}")
        self.class_weights = weights
        self.model = model
        self.window = float(window)
        self.band = band
        self.harmonics = int(harmonics)
        self.seed = seed
        self.estimator_ = None
        self.inputs_: Inputs | None = None
        self.summary_: dict = {}

    # --- features -------------------------------------------------------------------
    def _check_fs(self, fs) -> float:
        if not (isinstance(fs, (int, float)) and math.isfinite(fs) and fs > 0):
            raise ValueError(f"fs = {fs!r} is invalid: accepted a sampling rate > 0 [Hz]")
        if self.band is not None and self.band[1] >= fs / 2:
            raise ValueError(f"fs = {fs:g} Hz is too low for the band {self.band[0]:g}-"
                             f"{self.band[1]:g} Hz: accepted fs > {2 * self.band[1]:g} Hz")
        return float(fs)

    def features(self, x, fs: float, shaft_hz: float, bearing) -> np.ndarray:
        """The feature rows of every window of one signal (no checkpoint checks)."""
        fs = self._check_fs(fs)
        if not (isinstance(shaft_hz, (int, float)) and shaft_hz > 0):
            raise ValueError(f"shaft_hz = {shaft_hz!r} is invalid: accepted a speed > 0 [Hz]")
        return window_features(cut(x, fs, self.window), fs, kinematics(bearing, shaft_hz),
                               band=self.band, harmonics=self.harmonics)

    def record_features(self, records) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Features, labels (indices of :data:`CLASSES`) and record index of every
        window of :class:`datasets.rig_records.RigRecord` records."""
        feats, labels, owner = [], [], []
        for i, r in enumerate(records):
            rows = self.features(r.signal, r.fs, r.shaft_hz, r.rig)
            feats.append(rows)
            labels += [CLASSES.index(r.label)] * len(rows)
            owner += [i] * len(rows)
        return np.vstack(feats), np.array(labels), np.array(owner)

    # --- fitting --------------------------------------------------------------------
    def _estimator(self):
        if self.model == "trees":
            from sklearn.ensemble import HistGradientBoostingClassifier

            return HistGradientBoostingClassifier(max_iter=200, learning_rate=0.08,
                                                  max_leaf_nodes=15, l2_regularization=1.0,
                                                  random_state=self.seed)
        from sklearn.linear_model import LogisticRegression
        from sklearn.pipeline import make_pipeline
        from sklearn.preprocessing import StandardScaler

        return make_pipeline(StandardScaler(), LogisticRegression(C=0.3, max_iter=5000))

    def fit_features(self, features: np.ndarray, labels: np.ndarray, *, bearings: dict,
                     fs_range, shaft_hz_range) -> RigClassifier:
        """Fit on precomputed feature rows; the ranges and bearings are what
        :meth:`predict` will accept."""
        labels = np.asarray(labels)
        if set(np.unique(labels)) != set(range(len(CLASSES))):
            raise ValueError(f"labels hold classes {sorted(set(labels.tolist()))}: accepted "
                             f"all of 0..{len(CLASSES) - 1} ({', '.join(CLASSES)})")
        self.estimator_ = self._estimator().fit(features, labels)
        self.inputs_ = Inputs(window=self.window, band=self.band, harmonics=self.harmonics,
                              bearings={k: geometry(k) if v is None else v
                                        for k, v in bearings.items()},
                              fs_range=tuple(float(v) for v in fs_range),
                              shaft_hz_range=tuple(float(v) for v in shaft_hz_range))
        return self

    def fit(self, records) -> RigClassifier:
        """Fit on simulated records (:func:`datasets.rig_records.generate`)."""
        x, y, _ = self.record_features(records)
        fs = [r.fs for r in records]
        speed = [r.shaft_hz for r in records]
        self.summary_ = {"records": len(records), "windows": int(len(y))}
        return self.fit_features(x, y, bearings={r.rig: None for r in records},
                                 fs_range=(min(fs), max(fs)),
                                 shaft_hz_range=(min(speed), max(speed)))

    # --- prediction -----------------------------------------------------------------
    def check_inputs(self, x, fs, shaft_hz, bearing) -> str:
        """Refuse what the checkpoint was not trained for; returns the bearing's key."""
        if self.inputs_ is None:
            raise ValueError("the classifier is not fitted: call fit or load")
        fs = self._check_fs(fs)
        lo, hi = self.inputs_.fs_range
        if not lo * (1 - FS_TOLERANCE) <= fs <= hi * (1 + FS_TOLERANCE):
            raise ValueError(f"fs = {fs:g} Hz is invalid: accepted {lo:g}-{hi:g} Hz "
                             "(the sampling rates this classifier was trained at)")
        lo, hi = self.inputs_.shaft_hz_range
        if not (isinstance(shaft_hz, (int, float))
                and lo * (1 - FS_TOLERANCE) <= shaft_hz <= hi * (1 + FS_TOLERANCE)):
            raise ValueError(f"shaft_hz = {shaft_hz!r} is invalid: accepted {lo:.4g}-{hi:.4g} "
                             "Hz (the speeds this classifier was trained at)")
        name, _ = _bearing(bearing)
        g = geometry(bearing)
        matches = [key for key, trained in self.inputs_.bearings.items()
                   if all(math.isclose(g[k], trained[k], rel_tol=1e-6) for k in GEOMETRY)]
        if not matches:
            raise ValueError(f"bearing = {name or bearing!r} is invalid: its geometry {g} is "
                             f"none of the bearings this classifier was trained for "
                             f"({', '.join(self.inputs_.bearings)})")
        n = int(round(self.window * fs))
        size = np.asarray(x).size
        if size < n:
            raise ValueError(f"window = {self.window:g} s needs {n} samples at fs = {fs:g} Hz:"
                             f" the signal has {size} (signal too short for the window)")
        return matches[0]

    def predict_proba(self, x, fs: float, shaft_hz: float, bearing) -> np.ndarray:
        """Class probabilities (n_windows, len(CLASSES)) of every window of ``x``."""
        self.check_inputs(x, fs, shaft_hz, bearing)
        return self.estimator_.predict_proba(self.features(x, fs, shaft_hz, bearing))

    def predict(self, x, fs: float, shaft_hz: float, bearing) -> np.ndarray:
        """The class (one of :data:`CLASSES`) of every window of ``x``.

        Parameters
        ----------
        x : array_like
            One accelerometer channel, any unit.
        fs : float
            Its sampling rate [Hz].
        shaft_hz : float
            The shaft (inner race) speed [Hz].
        bearing : str or sim.Bearing
            The bearing (a name of :data:`sim.NAMED_BEARINGS` or its geometry).

        Raises
        ------
        ValueError
            Naming the field (``fs``, ``shaft_hz``, ``bearing``, ``window``) where the
            input is not what the classifier was trained for.
        """
        return np.array([CLASSES[i] for i in self.decide(
            self.predict_proba(x, fs, shaft_hz, bearing))])

    def decide(self, proba) -> np.ndarray:
        """The class index of each row of probabilities: the largest weighted one
        (``class_weights``; a tie goes to the earlier class)."""
        return (np.asarray(proba) * self.class_weights).argmax(axis=1)

    # --- checkpoint -----------------------------------------------------------------
    def meta(self) -> dict:
        import sklearn

        inputs = self.inputs_
        return {"format": FORMAT, "model": self.model, "classes": list(CLASSES),
                "features": feature_names(self.harmonics), "window_s": inputs.window,
                "band_hz": None if inputs.band is None else list(inputs.band),
                "harmonics": inputs.harmonics, "bearings": inputs.bearings,
                "fs_range_hz": list(inputs.fs_range),
                "shaft_hz_range": list(inputs.shaft_hz_range), "seed": self.seed,
                "class_weights": self.class_weights.tolist(),
                "sklearn": sklearn.__version__, "summary": self.summary_}

    def save(self, path) -> Path:
        """Write the checkpoint (``.npz``: ``meta`` JSON, ``estimator`` pickled)."""
        if self.estimator_ is None:
            raise ValueError("the classifier is not fitted: nothing to save")
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        blob = np.frombuffer(pickle.dumps(self.estimator_, protocol=4), dtype=np.uint8)
        with open(path, "wb") as fh:
            np.savez_compressed(fh, meta=np.array(json.dumps(self.meta(), sort_keys=True)),
                                estimator=blob)
        return path

    @classmethod
    def load(cls, path) -> RigClassifier:
        """A checkpoint written by :meth:`save` (trusted files only: it unpickles)."""
        data = np.load(Path(path), allow_pickle=False)
        meta = json.loads(str(data["meta"]))
        if meta.get("format") != FORMAT:
            raise ValueError(f"{path}: format = {meta.get('format')!r}: accepted {FORMAT!r}")
        band = None if meta["band_hz"] is None else tuple(meta["band_hz"])
        out = cls(model=meta["model"], window=meta["window_s"], band=band,
                  harmonics=meta["harmonics"], seed=meta["seed"],
                  class_weights=meta.get("class_weights"))  # absent before v3: all 1
        out.estimator_ = pickle.load(io.BytesIO(data["estimator"].tobytes()))
        out.inputs_ = Inputs(window=meta["window_s"], band=band, harmonics=meta["harmonics"],
                             bearings=meta["bearings"], fs_range=tuple(meta["fs_range_hz"]),
                             shaft_hz_range=tuple(meta["shaft_hz_range"]))
        out.summary_ = meta.get("summary", {})
        return out
