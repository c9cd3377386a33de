"""Checkpoints of the 1D-CNN: written atomically, read without unpickling code.

A checkpoint is a dict saved by :func:`torch.save` with ``format`` =
:data:`CHECKPOINT_FORMAT` beside what its writer puts in: ``train.py`` the
:meth:`models.learned.training.Fitter.state_dict` (network, optimizer, scheduler,
scaler, epoch, best value, history, RNG states), the run's ``config`` and
``meta``; :meth:`models.learned.cnn_diagnoser.CNNDiagnoser.save` the network and
``meta``. ``meta`` is what a diagnoser needs to read records as the network
was trained to: the network's keyword arguments, the input length, fs, the
thresholds and the preprocessing settings (``preprocess``: those of
:class:`datasets.preprocess.Preprocessor`).

Format 1 has not changed with the preprocessing's angle reference: the
order-domain resampling takes the measured (noisy) record itself as its angle
reference in training, evaluation and inference alike. A network trained
before that change (2026-12-18: ``train.py`` runs with ``data.order_domain``
and noise) was trained and evaluated on records resampled at their clean
record's angle, while :class:`~models.learned.cnn_diagnoser.CNNDiagnoser` (the
benchmark) has always read them at their own; what such a checkpoint's
network sees at inference is unchanged. The clean and the measured angle
differ little: by at most 0.12 of an angle step at -10 dB on 32 records of the
small dataset (2 s at 5120 Hz, 1024 samples per revolution, five noise draws
each).
"""

from __future__ import annotations

import os
from pathlib import Path

import torch

CHECKPOINT_FORMAT = "planet-bearing-ias/cnn/1"
"""What :func:`load_checkpoint` accepts (see the module docstring)."""


def save_checkpoint(path, payload: dict) -> Path:
    """Write a checkpoint atomically (a temporary file renamed onto ``path``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    torch.save({"format": CHECKPOINT_FORMAT, **payload}, tmp)
    os.replace(tmp, path)
    return path


def load_checkpoint(path) -> dict:
    """Read a checkpoint of this module (tensors to the CPU; no code is unpickled).

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist (the message names it).
    ValueError
        If the file is not a checkpoint of this format.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"checkpoint {path} does not exist")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # a truncated or foreign file
        raise ValueError(f"{path} cannot be read as a checkpoint: {err}") from None
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        found = state.get("format") if isinstance(state, dict) else type(state).__name__
        raise ValueError(f"{path} is not a CNN checkpoint of format {CHECKPOINT_FORMAT!r} "
                         f"(found {found!r})")
    return state


PUBLISHED_KEYS = ("format", "model", "meta", "config", "history", "best_epoch", "epoch")
"""What :func:`publish_checkpoint` keeps: the network, what reads records for it, and the
run's config and history (the optimizer's and the RNGs' states only serve a resumed run)."""


def publish_checkpoint(source, destination) -> Path:
    """A ``train.py`` checkpoint without its training state, for a user to run at once.

    The network, ``meta``, the run's ``config`` and its history, about a third of
    the size; a diagnoser reads it as it reads the original (``train.py`` cannot
    resume from it). Written atomically.
    """
    state = load_checkpoint(source)
    kept = {k: state[k] for k in PUBLISHED_KEYS if k in state and k != "format"}
    return save_checkpoint(destination, kept)


def main(argv=None) -> int:
    """``python -m models.learned.checkpoint SOURCE DESTINATION``: :func:`publish_checkpoint`."""
    import argparse

    parser = argparse.ArgumentParser(description=publish_checkpoint.__doc__.splitlines()[0])
    parser.add_argument("source", help="a train.py run's checkpoint (best.pt)")
    parser.add_argument("destination", help="the checkpoint to write")
    args = parser.parse_args(argv)
    try:
        path = publish_checkpoint(args.source, args.destination)
    except (FileNotFoundError, ValueError) as err:
        parser.error(str(err))
    print(f"{path}: {path.stat().st_size / 1e6:.1f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
