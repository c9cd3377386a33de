"""The optimizer and learning-rate schedule of a training config (``optimizer.*``).

:func:`optimizer_and_schedule` builds them from ``configs/optimizer/*.yaml``'s fields
(AdamW or SGD; a cosine schedule over the run, a plateau schedule, or none);
:func:`plateau_stop` gives the :class:`~models.learned.training.Fitter` the plateau
criterion that ends a plateau schedule. Bad fields raise ValueError naming the field
and its accepted range (``train.py`` turns it into its ConfigError).
"""

from __future__ import annotations

import torch

from models.learned.training import MONITORS

#: ``optimizer.plateau``'s defaults where the config leaves them out.
PLATEAU = {"factor": 0.5, "patience": 3, "min_lr": 1.0e-5}


def plateau_settings(opt) -> tuple[float, int, float]:
    """``optimizer.plateau``'s factor, patience [epochs] and min_lr, checked."""
    plateau = {**PLATEAU, **(opt.get("plateau") or {})}
    factor, patience, floor = plateau["factor"], plateau["patience"], plateau["min_lr"]
    if not (isinstance(factor, (int, float)) and 0 < factor < 1):
        raise ValueError(f"optimizer.plateau.factor = {factor!r}: accepted 0 < factor < 1")
    if isinstance(patience, bool) or not isinstance(patience, int) or patience < 1:
        raise ValueError(f"optimizer.plateau.patience = {patience!r}: accepted an integer "
                         ">= 1 [epochs]")
    if not (isinstance(floor, (int, float)) and 0 < floor < float(opt["lr"])):
        raise ValueError(f"optimizer.plateau.min_lr = {floor!r}: accepted 0 < min_lr < "
                         f"optimizer.lr = {opt['lr']}")
    return float(factor), int(patience), float(floor)


def plateau_stop(opt) -> dict:
    """The Fitter's ``stop_at_lr`` and ``plateau_patience`` under a plateau schedule (stop
    once the LR is at ``min_lr`` and its patience has passed there); ``{}`` otherwise."""
    if str(opt["scheduler"]) != "plateau":
        return {}
    _, patience, floor = plateau_settings(opt)
    return {"stop_at_lr": floor, "plateau_patience": patience}


def optimizer_and_schedule(params, opt, max_epochs: int, monitor: str):
    """The optimizer of ``params`` and its LR scheduler (or None) of the ``optimizer.*``
    fields ``opt``; ``max_epochs`` is the cosine schedule's length, ``monitor`` what a
    plateau schedule watches (one of :data:`models.learned.training.MONITORS`)."""
    name, lr = str(opt["name"]), opt["lr"]
    if isinstance(lr, bool) or not (isinstance(lr, (int, float)) and lr > 0):
        raise ValueError(f"optimizer.lr = {lr!r}: accepted a number > 0")
    if name == "adamw":
        optimizer = torch.optim.AdamW(params, lr=float(lr),
                                      weight_decay=float(opt["weight_decay"]),
                                      betas=tuple(opt.get("betas") or (0.9, 0.999)))
    elif name == "sgd":
        optimizer = torch.optim.SGD(params, lr=float(lr),
                                    momentum=float(opt.get("momentum") or 0.0),
                                    weight_decay=float(opt["weight_decay"]))
    else:
        raise ValueError(f"optimizer.name = {name!r}: accepted 'adamw' or 'sgd'")
    schedule = str(opt["scheduler"])
    if schedule == "cosine":
        scheduler = torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, T_max=max_epochs)
    elif schedule == "plateau":
        factor, patience, floor = plateau_settings(opt)
        scheduler = torch.optim.lr_scheduler.ReduceLROnPlateau(
            optimizer, mode=MONITORS.get(monitor, "min"), factor=factor, patience=patience,
            min_lr=floor)
    elif schedule in ("none", "None"):
        scheduler = None
    else:
        raise ValueError(f"optimizer.scheduler = {schedule!r}: accepted cosine, plateau or "
                         "none")
    return optimizer, scheduler
