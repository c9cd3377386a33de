"""The figures a training run writes beside its checkpoints: the test split's confusion
matrix of compound classes and the training curves (``train.py``)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def short_class_name(cid: int) -> str:
    """Compact class name for figures: H, or kinds as DI, DO, DB, LI, LO, LB joined by +."""
    from datasets.labels import kinds_of_class

    kinds = kinds_of_class(int(cid))
    return "+".join(k[0].upper() + k.split("_")[1][0].upper() for k in kinds) or "H"


def confusion_figure(true_class, pred_class, path: Path) -> Path:
    """Confusion matrix of compound classes (sklearn.metrics) as a figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from sklearn.metrics import ConfusionMatrixDisplay, confusion_matrix

    labels = np.unique(np.concatenate([true_class, pred_class]))
    cm = confusion_matrix(true_class, pred_class, labels=labels)
    size = min(max(4.0, 0.45 * labels.size + 2.5), 20.0)
    font = 9 if labels.size <= 24 else 6
    fig, ax = plt.subplots(figsize=(size, size))
    ConfusionMatrixDisplay(cm, display_labels=[short_class_name(c) for c in labels]).plot(
        ax=ax, colorbar=False, xticks_rotation=90, values_format="d",
        text_kw={"fontsize": font})
    ax.tick_params(labelsize=font)
    ax.set_title("compound class, test split\n(D/L: distributed/localized; "
                 "I/O/B: inner/outer/ball; H: healthy)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def curves_figure(rows: list[dict], path: Path, best_epoch: int | None = None) -> Path:
    """Training curves: losses, and validation exact match / macro-F1, per epoch."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    epoch = [r["epoch"] for r in rows]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    for key, label in (("train_loss", "train"), ("val_loss", "val")):
        a.plot(epoch, [r.get(key, math.nan) for r in rows], marker=".", label=label)
    a.set_xlabel("epoch")
    a.set_ylabel("loss (BCE + w MSE)")
    a.set_yscale("log")
    for key, label in (("val_exact_match", "val exact match"), ("val_macro_f1",
                                                                "val macro-F1")):
        b.plot(epoch, [r.get(key, math.nan) for r in rows], marker=".", label=label)
    b.set_xlabel("epoch")
    b.set_ylim(0, 1.02)
    for ax in (a, b):
        if best_epoch:
            ax.axvline(best_epoch, color="0.6", ls="--", lw=1, label="best (val)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
