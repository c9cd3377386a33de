"""Calibration of the per-kind presence probabilities: ECE, reliability, temperature.

A :class:`~models.base.Diagnosis` gives, per record, six independent presence
probabilities (``scores``, one per fault kind): a multi-label problem, six
binary ones side by side. This module asks whether those probabilities mean
what they say (of the records given 0.8, do 80 % hold the kind?) and corrects
them with temperature scaling fitted on a validation split:

- :func:`reliability_curve` and :func:`expected_calibration_error`, on
  :func:`sklearn.calibration.calibration_curve`'s bins;
- :func:`reliability_diagram`, the figure;
- :func:`fit_temperature` and :func:`apply_temperature`;
- :func:`calibration_report`, all of it for a validation and a test split.

Torch-free: it reads probabilities, not networks.

References
----------
.. [1] M. P. Naeini, G. F. Cooper and M. Hauskrecht, "Obtaining well
   calibrated probabilities using Bayesian binning", AAAI 2015.
.. [2] C. Guo, G. Pleiss, Y. Sun and K. Q. Weinberger, "On calibration of
   modern neural networks", ICML 2017.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import NamedTuple

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.special import expit, log_expit, logit
from sklearn.calibration import calibration_curve
from sklearn.metrics import brier_score_loss

from sim import FAULT_KINDS

STRATEGIES = ("uniform", "quantile")
"""How the bins are set: equal widths on [0, 1], or equal counts (sklearn's names)."""

AVERAGES = ("micro", "macro", None)
"""How :func:`expected_calibration_error` pools the kinds (sklearn's names)."""

EPS = 1e-7
"""Probabilities are clipped to [EPS, 1 - EPS] before their logit is taken. A
float32 sigmoid (the CNN's) cannot tell a score from 1 closer than about 6e-8,
so 1e-7 maps a saturated score to about the largest logit (+-16.1) it could
carry, instead of an infinite one that no temperature could move."""


class Reliability(NamedTuple):
    """The bins of a reliability diagram (every bin, the empty ones NaN).

    Attributes
    ----------
    edges : ndarray
        (n_bins + 1,) bin edges; bin b holds (edges[b], edges[b + 1]], the
        first one [edges[0], edges[1]] (sklearn's ``calibration_curve``).
    counts : ndarray
        (n_bins,) int, the probabilities in each bin.
    mean_predicted : ndarray
        (n_bins,) the mean predicted probability in each bin ("confidence").
    fraction_positive : ndarray
        (n_bins,) the fraction of positives in each bin ("accuracy").
    """

    edges: np.ndarray
    counts: np.ndarray
    mean_predicted: np.ndarray
    fraction_positive: np.ndarray

    @property
    def ece(self) -> float:
        """sum_b (|B_b| / N) |fraction_positive_b - mean_predicted_b| over the non-empty bins."""
        full = self.counts > 0
        gap = np.abs(self.fraction_positive[full] - self.mean_predicted[full])
        return float(np.sum(self.counts[full] / self.counts.sum() * gap))


def _finite(name: str, values, accepted: str) -> np.ndarray:
    """``values`` as a finite float (n,) or (n, k) array, or a ValueError naming it."""
    x = np.asarray(values, dtype=float)
    if x.ndim not in (1, 2) or x.shape[0] == 0 or x.size == 0:
        raise ValueError(f"{name} has shape {x.shape}: accepted (n,) or (n, kinds) with n >= 1")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} holds non-finite values: accepted {accepted}")
    return x


def _probabilities(name: str, values) -> np.ndarray:
    """``values`` as a float (n,) or (n, k) array of probabilities, or a ValueError naming it."""
    p = _finite(name, values, "probabilities in [0, 1]")
    if p.min() < 0 or p.max() > 1:
        raise ValueError(f"{name} holds values in [{p.min():g}, {p.max():g}]: accepted "
                         "probabilities in [0, 1]")
    return p


def _logits(name: str, values) -> np.ndarray:
    """``values`` as a float (n,) or (n, k) array of finite logits, or a ValueError naming it."""
    return _finite(name, values, "finite logits")


def _truth(name: str, values, shape: tuple) -> np.ndarray:
    """``values`` as a bool array of ``shape`` (0/1 or bool), or a ValueError naming it."""
    y = np.asarray(values)
    if y.shape != shape:
        raise ValueError(f"{name} has shape {y.shape}: accepted {shape}, one 0/1 label per "
                         "probability")
    if y.dtype != bool and not np.isin(y, (0, 1)).all():
        raise ValueError(f"{name} holds values other than 0 and 1: accepted 0/1 or bool labels")
    return y.astype(bool)


def _bins(n_bins, strategy: str) -> int:
    """Check ``n_bins`` and ``strategy``; the number of bins."""
    if isinstance(n_bins, bool) or not isinstance(n_bins, (int, np.integer)) or n_bins < 1:
        raise ValueError(f"n_bins = {n_bins!r}: accepted an integer >= 1")
    if strategy not in STRATEGIES:
        raise ValueError(f"strategy = {strategy!r}: accepted one of {STRATEGIES}")
    return int(n_bins)


def reliability_curve(probabilities, truth, n_bins: int = 15,
                      strategy: str = "uniform") -> Reliability:
    """The reliability bins of binary probabilities, every kind pooled.

    Parameters
    ----------
    probabilities : array_like
        (n,) or (n, kinds) presence probabilities in [0, 1]; a 2-D array is
        flattened into one binary set of n * kinds probabilities.
    truth : array_like
        0/1 or bool labels of the same shape.
    n_bins : int
        Number of bins.
    strategy : {"uniform", "quantile"}
        Equal-width bins on [0, 1], or bins of equal counts (edges at the
        probabilities' quantiles), as in ``sklearn.calibration.calibration_curve``.

    Returns
    -------
    Reliability
        Edges, counts, mean predicted probability and fraction of positives
        of every bin (NaN where empty).

    Notes
    -----
    The fractions and means are sklearn's ``calibration_curve``. It drops the
    empty bins and does not return the counts, so the counts are taken here on
    the very bins it uses (its edges, and its ``searchsorted`` on the inner
    ones: a probability on an edge belongs to the bin below, which
    ``numpy.histogram``'s half-open bins would not give).
    """
    n_bins = _bins(n_bins, strategy)
    p = _probabilities("probabilities", probabilities)
    y = _truth("truth", truth, p.shape)
    p, y = p.ravel(), y.ravel().astype(int)
    if strategy == "uniform":
        edges = np.linspace(0.0, 1.0, n_bins + 1)
    else:
        edges = np.percentile(p, np.linspace(0, 1, n_bins + 1) * 100)
    counts = np.bincount(np.searchsorted(edges[1:-1], p), minlength=n_bins)
    fraction, mean = calibration_curve(y, p, n_bins=n_bins, strategy=strategy)
    full = counts > 0
    if full.sum() != fraction.size:  # a change of sklearn's binning would show here
        raise RuntimeError(f"calibration_curve gave {fraction.size} non-empty bins, the "
                           f"counts {full.sum()}: its bins are no longer these")
    mean_predicted = np.full(n_bins, np.nan)
    fraction_positive = np.full(n_bins, np.nan)
    mean_predicted[full], fraction_positive[full] = mean, fraction
    return Reliability(edges, counts, mean_predicted, fraction_positive)


def expected_calibration_error(probabilities, truth, n_bins: int = 15,
                               strategy: str = "uniform", average: str | None = "micro"):
    """Expected calibration error of binary (per-kind presence) probabilities.

    ``ECE = sum_b (|B_b| / N) |acc_b - conf_b|`` over the bins B_b of the
    probabilities ([1]_, [2]_ eq. 3), in its binary "reliability" form: conf_b
    is the mean predicted probability of presence in bin b and acc_b the
    fraction of positives there, the two axes of the reliability diagram
    (:func:`reliability_curve`).

    That form, rather than Guo et al.'s top-label one (conf = the largest
    class probability, acc = the share of argmax predictions right), because
    the kinds are independent binary questions, not one softmax: each
    presence probability p claims that a fraction p of such records hold the
    kind, and that is what the reliability form checks, over the whole of
    [0, 1]. The top-label form would fold p and 1 - p into [0.5, 1] and
    could not tell an over-confident "absent" from an over-confident
    "present". Guo et al.'s 15 equal-width bins are the default.

    Parameters
    ----------
    probabilities : array_like
        (n,) or (n, kinds) presence probabilities in [0, 1].
    truth : array_like
        0/1 or bool labels of the same shape.
    n_bins : int
        Number of bins.
    strategy : {"uniform", "quantile"}
        Equal-width bins on [0, 1] or equal-count bins (:func:`reliability_curve`).
    average : {"micro", "macro", None}
        ``"micro"``: every (record, kind) probability pooled into one binary
        set (sklearn's name for pooling the labels); ``"macro"``: the mean of
        the kinds' ECEs; None: each kind's ECE.

    Returns
    -------
    float or ndarray
        The ECE in [0, 1]; with ``average=None``, a (kinds,) array (a 1-D
        input is one kind).
    """
    if average not in AVERAGES:
        raise ValueError(f"average = {average!r}: accepted one of {AVERAGES}")
    p = _probabilities("probabilities", probabilities)
    y = _truth("truth", truth, p.shape)
    if average == "micro":
        return reliability_curve(p, y, n_bins, strategy).ece
    p2, y2 = p.reshape(p.shape[0], -1), y.reshape(y.shape[0], -1)
    per_kind = np.array([reliability_curve(p2[:, k], y2[:, k], n_bins, strategy).ece
                         for k in range(p2.shape[1])])
    return per_kind if average is None else float(per_kind.mean())


def _temperature(temperature, n_kinds: int) -> np.ndarray:
    """``temperature`` as a float array, scalar or (n_kinds,), each finite and > 0."""
    t = np.asarray(temperature, dtype=float)
    if t.ndim not in (0, 1) or (t.ndim == 1 and t.shape != (n_kinds,)):
        raise ValueError(f"temperature has shape {t.shape}: accepted a scalar or "
                         f"({n_kinds},), one per kind")
    if not np.all(np.isfinite(t)) or np.any(t <= 0):
        raise ValueError(f"temperature = {temperature!r}: accepted finite values > 0")
    return t


def _to_logits(name: str, scores, logits: bool, eps: float) -> np.ndarray:
    """The logits of ``scores``: as given, or logit(clip(p, eps, 1 - eps))."""
    if not (0 < eps < 0.5):
        raise ValueError(f"eps = {eps!r}: accepted 0 < eps < 0.5")
    if logits:
        return _logits(name, scores)
    return logit(np.clip(_probabilities(name, scores), eps, 1 - eps))


def _bce(z: np.ndarray, y: np.ndarray, temperature) -> float:
    """Mean binary cross-entropy of sigmoid(z / T) against y (T a scalar or one per
    column), on log-sigmoids: no 0 * log 0, no overflow at large logits."""
    u = z / temperature
    return float(-np.mean(np.where(y, log_expit(u), log_expit(-u))))


def fit_temperature(scores, truth, *, logits: bool = False, per_kind: bool = False,
                    bounds: tuple[float, float] = (1e-2, 1e2), eps: float = EPS):
    """The temperature T that minimises the cross-entropy of sigmoid(z / T).

    Temperature scaling [2]_ for sigmoid outputs: one parameter T > 0 divides
    every logit z, fitted by minimising the mean binary cross-entropy of
    sigmoid(z / T) against the labels of a validation split (never the test
    split). T > 1 softens over-confident probabilities, T < 1 sharpens; the
    ranking of the records, hence every AUROC, is unchanged.

    Parameters
    ----------
    scores : array_like
        (n,) or (n, kinds) presence probabilities in [0, 1] (z = logit(p),
        clipped to [eps, 1 - eps]), or logits with ``logits=True``.
    truth : array_like
        0/1 or bool labels of the same shape.
    logits : bool
        Whether ``scores`` are logits rather than probabilities.
    per_kind : bool
        One T per kind (column) rather than one shared by every kind. The
        shared T has one parameter for all n * kinds labels; per kind, each
        T rests on n labels only.
    bounds : (float, float)
        The range searched, 0 < low < high.
    eps : float
        Clipping of probabilities before their logit (:data:`EPS`).

    Returns
    -------
    float or ndarray
        T, or (kinds,) temperatures with ``per_kind``.

    Warns
    -----
    RuntimeWarning
        Where the optimum lies on a bound: perfectly separated validation
        scores drive T towards 0, inverted ones towards infinity.

    Notes
    -----
    ``scipy.optimize.minimize_scalar`` (bounded Brent) over log T: the
    cross-entropy is convex in 1/T, so it has one minimum in log T, and log T
    searches over- and under-confidence on the same footing.
    """
    low, high = (float(b) for b in bounds)
    if not (0 < low < high < math.inf):
        raise ValueError(f"bounds = {bounds!r}: accepted (low, high) with 0 < low < high < inf")
    z = _to_logits("scores", scores, logits, eps)
    y = _truth("truth", truth, z.shape)

    def fit(zk: np.ndarray, yk: np.ndarray) -> float:
        res = minimize_scalar(lambda log_t: _bce(zk, yk, math.exp(log_t)),
                              bounds=(math.log(low), math.log(high)), method="bounded")
        t = math.exp(res.x)
        if min(res.x - math.log(low), math.log(high) - res.x) < 1e-3:
            warnings.warn(f"fit_temperature: the optimum lies on the bound T = {t:.3g} of "
                          f"bounds = {bounds}: the validation scores are (nearly) perfectly "
                          "separated or inverted; widen bounds or use more validation "
                          "records", RuntimeWarning, stacklevel=3)
        return t

    if not per_kind:
        return fit(z.ravel(), y.ravel())
    z2, y2 = z.reshape(z.shape[0], -1), y.reshape(y.shape[0], -1)
    return np.array([fit(z2[:, k], y2[:, k]) for k in range(z2.shape[1])])


def apply_temperature(scores, temperature, *, logits: bool = False,
                      eps: float = EPS) -> np.ndarray:
    """sigmoid(z / T): the probabilities after temperature scaling.

    Parameters
    ----------
    scores : array_like
        (n,) or (n, kinds) probabilities in [0, 1] (z = logit of them, clipped
        to [eps, 1 - eps] as in :func:`fit_temperature`, so that the map
        applied is the one fitted), or logits with ``logits=True``.
    temperature : float or array_like
        T > 0, or (kinds,) temperatures, one per column.
    logits : bool
        Whether ``scores`` are logits.
    eps : float
        Clipping of probabilities before their logit.

    Returns
    -------
    ndarray
        Probabilities of the shape of ``scores``. At T = 1 they are the
        scores themselves, but for those within eps of 0 or 1, which come
        back clipped to [eps, 1 - eps].
    """
    z = _to_logits("scores", scores, logits, eps)
    t = _temperature(temperature, z.shape[-1] if z.ndim == 2 else 1)
    return expit(z / t)


def _brier(p: np.ndarray, y: np.ndarray) -> float:
    # labels=(0, 1): a kind absent (or present) in every record of a split is still scored.
    return float(brier_score_loss(y.astype(int), p, labels=[0, 1]))


def calibration_report(p_val, y_val, p_test, y_test, n_bins: int = 15, *,
                       per_kind_temperature: bool = False, strategy: str = "uniform",
                       kind_names=FAULT_KINDS) -> dict:
    """Temperature fitted on validation; ECE and Brier score on test, before and after.

    Parameters
    ----------
    p_val, y_val : array_like
        (n_val, kinds) presence probabilities and 0/1 truth of the validation
        split, on which T is fitted.
    p_test, y_test : array_like
        (n_test, kinds) the same of the test split, on which it is scored.
    n_bins : int
        Bins of the ECE.
    per_kind_temperature : bool
        One T per kind rather than one shared (:func:`fit_temperature`).
    strategy : {"uniform", "quantile"}
        The ECE's bins.
    kind_names : sequence of str
        The kinds' names, one per column (default sim.FAULT_KINDS).

    Returns
    -------
    dict
        JSON-serialisable: ``temperature`` (a float, or {kind: T}),
        ``per_kind_temperature``, ``n_bins``, ``strategy``, ``n_val``,
        ``n_test`` (records); ``validation_bce`` and, on the test split,
        ``ece`` (every kind pooled, :func:`expected_calibration_error`'s
        "micro"), ``brier`` (pooled), each {"before", "after"}; and
        ``per_kind`` {kind: {"ece": {...}, "brier": {...}}}.
    """
    pv, pt = _probabilities("p_val", p_val), _probabilities("p_test", p_test)
    if pv.ndim != 2 or pt.ndim != 2 or pv.shape[1] != pt.shape[1]:
        raise ValueError(f"p_val has shape {pv.shape}, p_test {pt.shape}: accepted "
                         "(n_val, kinds) and (n_test, kinds), the same kinds")
    yv, yt = _truth("y_val", y_val, pv.shape), _truth("y_test", y_test, pt.shape)
    names = [str(k) for k in kind_names]
    if len(names) != pv.shape[1]:
        raise ValueError(f"kind_names has {len(names)} names: accepted {pv.shape[1]}, one per "
                         "column")
    _bins(n_bins, strategy)
    t = fit_temperature(pv, yv, per_kind=per_kind_temperature)
    # "before" is the scores as given: their ECE and Brier score need no logit.
    after = {"test": apply_temperature(pt, t)}
    zv = logit(np.clip(pv, EPS, 1 - EPS))

    def ece(p, y):
        return expected_calibration_error(p, y, n_bins, strategy)

    return {
        "temperature": (dict(zip(names, map(float, t), strict=True)) if per_kind_temperature
                        else float(t)),
        "per_kind_temperature": bool(per_kind_temperature),
        "n_bins": int(n_bins), "strategy": strategy,
        "n_val": int(pv.shape[0]), "n_test": int(pt.shape[0]),
        "validation_bce": {"before": _bce(zv, yv, 1.0), "after": _bce(zv, yv, t)},
        "ece": {"before": ece(pt, yt), "after": ece(after["test"], yt)},
        "brier": {"before": _brier(pt.ravel(), yt.ravel()),
                  "after": _brier(after["test"].ravel(), yt.ravel())},
        "per_kind": {name: {"ece": {"before": ece(pt[:, k], yt[:, k]),
                                    "after": ece(after["test"][:, k], yt[:, k])},
                            "brier": {"before": _brier(pt[:, k], yt[:, k]),
                                      "after": _brier(after["test"][:, k], yt[:, k])}}
                     for k, name in enumerate(names)},
    }


def reliability_diagram(probabilities, truth, path, n_bins: int = 15,
                        title: str = "reliability of the presence probabilities",
                        after=None, *, temperature=None, strategy: str = "uniform",
                        dpi: int = 100) -> Path:
    """The reliability diagram, saved to ``path`` (Agg, no display needed).

    Parameters
    ----------
    probabilities : array_like
        (n,) or (n, kinds) presence probabilities, every kind pooled.
    truth : array_like
        0/1 or bool labels of the same shape.
    path : str or Path
        Where the figure goes (its suffix sets the format, e.g. ``.png``).
    n_bins : int
        Number of bins.
    title : str
        The figure's title.
    after : array_like, optional
        The same records' probabilities after temperature scaling, drawn in a
        panel beside the first, against the same truth.
    temperature : float or array_like, optional
        The T that gave ``after``, for its panel's title.
    strategy : {"uniform", "quantile"}
        The bins (:func:`reliability_curve`).
    dpi : int
        Resolution: the figure is 5 x 5 in, 10 x 5 in with ``after``.

    Returns
    -------
    Path
        ``path``.

    Notes
    -----
    Each panel: above, the fraction of positives against the mean predicted
    probability of every non-empty bin, with the diagonal of perfect
    calibration and the ECE in the legend; below, the number of probabilities
    in each bin, on a log scale (a confident diagnoser puts most of them in
    the two end bins, which would flatten the others on a linear one).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    panels = [("before scaling" if after is not None else "", probabilities)]
    if after is not None:
        t = "" if temperature is None else " (T = " + ", ".join(
            f"{v:.3g}" for v in np.atleast_1d(np.asarray(temperature, float))) + ")"
        panels.append((f"after temperature scaling{t}", after))
    curves = [reliability_curve(p, truth, n_bins, strategy) for _, p in panels]
    fig = Figure(figsize=(5 * len(panels), 5), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, len(panels), height_ratios=(3, 1), sharex=True, squeeze=False)
    fig.suptitle(title, fontsize=10)
    for col, ((label, _), rel) in enumerate(zip(panels, curves, strict=True)):
        top, bottom = axes[0, col], axes[1, col]
        top.plot([0, 1], [0, 1], ls="--", color="0.5", lw=1, label="perfectly calibrated")
        full = rel.counts > 0
        top.plot(rel.mean_predicted[full], rel.fraction_positive[full], "o-", color="C0",
                 label=f"ECE = {rel.ece:.3f} ({n_bins} bins)")
        top.set(xlim=(0, 1), ylim=(0, 1), ylabel="fraction of positives", title=label)
        top.grid(alpha=0.3)
        top.legend(loc="upper left", fontsize=8)
        bottom.bar(rel.edges[:-1], rel.counts, width=np.diff(rel.edges), align="edge",
                   color="C0", alpha=0.6, edgecolor="white")
        bottom.set_yscale("log")
        # From below 1: a bin's bar then starts at the axis, not at the smallest count.
        bottom.set_ylim(0.8, 2 * rel.counts.max())
        bottom.set(xlabel="mean predicted probability", ylabel="count")
    path = Path(path)
    fig.savefig(path)
    return path
