"""Simulating one record: the unit of work every executor runs.

:func:`simulate_record` takes only plain, picklable arguments (the resolved
config as a dict and the record index) so that any process, local or on a
Dask worker, can run it. Each process compiles the model once, in a numba
cache directory of its own (:func:`prepare_process`): workers never write a
shared cache at the same time (numba issue #4807).
"""

from __future__ import annotations

import os
import tempfile
import time
import traceback
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

_HEALTHY_CACHE: OrderedDict = OrderedDict()
_HEALTHY_CACHE_SIZE = 64
_CONFIGS: dict = {}


def prepare_process() -> None:
    """Give this process a numba cache of its own, before the model is imported."""
    if "NUMBA_CACHE_DIR" not in os.environ:
        os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix=f"numba-{os.getpid()}-")


def clear_caches() -> None:
    """Forget the healthy records kept for reuse (so that a timing starts cold)."""
    _HEALTHY_CACHE.clear()


def warm_up() -> None:
    """Compile (or load) the model's machine code in this process."""
    import sim

    sim.simulate(sim.Case(signal=sim.Signal(fs=2560.0, duration=0.05, settle_time=0.0)))


def _config(resolved: dict):
    """The validated config, built once per process (tasks carry it as plain data)."""
    import json

    from .schema import load_config

    key = json.dumps(resolved, sort_keys=True, default=str)
    if key not in _CONFIGS:
        _CONFIGS.clear()
        _CONFIGS[key] = load_config(resolved)
    return _CONFIGS[key]


def _healthy_key(case):
    """The cache key of a healthy case: None when its effects are random (it is then
    never the same simulation twice), else the case without its name and seed."""
    from dataclasses import replace

    if case.effects.random:
        return None
    return (case.gearbox, case.bearing, case.operating, case.signal,
            replace(case.effects, seed=0))


def _remember(case, record) -> None:
    key = _healthy_key(case)
    if key is not None and key not in _HEALTHY_CACHE:
        _HEALTHY_CACHE[key] = record
        if len(_HEALTHY_CACHE) > _HEALTHY_CACHE_SIZE:
            _HEALTHY_CACHE.popitem(last=False)


@dataclass
class RecordPlan:
    """What one record needs simulated, by role, before its labels can be computed.

    ``runs`` maps a role (``compound``, ``single:<k>``, ``twin``, ``reference``) to its
    case; ``alias`` maps a role to the role whose record it is (a healthy record is its
    own twin; on the ideal model the reference is the twin, one simulation);
    ``cached`` holds the roles a deterministic healthy run of an earlier record serves.
    """

    index: int
    spec: object
    case: object
    runs: dict = field(default_factory=dict)
    alias: dict = field(default_factory=dict)
    cached: dict = field(default_factory=dict)


def plan_record(config, index: int) -> RecordPlan:
    """The simulations record ``index`` needs: the compound, for two faults or more each
    fault alone and the label's healthy twin (the record's own randomness), and the
    healthy reference (independent randomness; on the ideal model the twin's run)."""
    from .sampling import draw_record

    ds = config.dataset
    spec = draw_record(config, index)
    case = spec.case(config)
    plan = RecordPlan(index=index, spec=spec, case=case, runs={"compound": case})
    twin = None
    if not case.faults:
        plan.alias["twin"] = "compound"
        twin = "compound"
    elif ds.contributions and len(case.faults) > 1:
        for k, fault in enumerate(case.faults):
            plan.runs[f"single:{k}"] = case.with_faults(fault, name=f"{case.name}-{fault.kind}")
        _healthy_run(plan, "twin", case.with_faults(name=f"{case.name}-healthy"))
        twin = "twin"
    if ds.reference:
        reference = spec.reference_case(config)
        if not reference.effects.random and twin is not None:
            plan.alias["reference"] = twin  # the same simulation
        else:
            _healthy_run(plan, "reference", reference)
    return plan


def _healthy_run(plan: RecordPlan, role: str, case) -> None:
    """Plan a healthy run, served by an earlier record's where it is the same."""
    key = _healthy_key(case)
    if key is not None and key in _HEALTHY_CACHE:
        plan.cached[role] = _HEALTHY_CACHE[key]
    else:
        plan.runs[role] = case


def record_labels_of(config, plan: RecordPlan, ias: dict) -> dict:
    """The contribution labels of a record from its simulated IAS by role.

    ``contributions`` (float32, 6): each fault's energy share
    (:func:`sim.analysis.fault_energy_shares`), 0 where absent; ``interaction``
    (float32): the share of the compound's fault response no single fault explains;
    ``contributions_coherence`` (float32, 6): the seed paper's coherence shares
    (:func:`sim.analysis.fault_contributions`). A fault alone explains all of its own
    response (share 1, nothing more simulated); a healthy record has none.
    """
    from sim import FAULT_KINDS
    from sim.analysis import fault_contributions, fault_energy_shares

    case, ds = plan.case, config.dataset
    shares = np.zeros(len(FAULT_KINDS), np.float32)
    coherence = np.zeros(len(FAULT_KINDS), np.float32)
    out = {"contributions": shares, "contributions_coherence": coherence,
           "interaction": np.float32(0.0)}
    if not ds.contributions:
        nan = np.full(len(FAULT_KINDS), np.nan, np.float32)
        return {"contributions": nan, "contributions_coherence": nan.copy(),
                "interaction": np.float32(np.nan)}
    if len(case.faults) == 1:
        k = FAULT_KINDS.index(case.faults[0].kind)
        shares[k] = coherence[k] = 1.0
    elif case.faults:
        compound, healthy = ias["compound"], ias["twin"]
        singles = [ias[f"single:{k}"] for k in range(len(case.faults))]
        gamma_shares, _ = fault_contributions(compound, singles, healthy, case.signal.fs,
                                              nperseg=ds.coherence_nperseg,
                                              band=tuple(ds.coherence_band))
        energy_shares, interaction = fault_energy_shares(compound, singles, healthy)
        for fault, c, e in zip(case.faults, gamma_shares, energy_shares, strict=True):
            k = FAULT_KINDS.index(fault.kind)
            coherence[k] = c
            shares[k] = e
        out["interaction"] = np.float32(interaction)
    return out


def assemble_record(config, plan: RecordPlan, ias: dict, simulations: int,
                    seconds: float) -> dict:
    """The stored record (see :func:`simulate_record`) from its simulated IAS by role."""
    import sim

    from .labels import record_labels
    from .sampling import record_seed

    case, spec, ds = plan.case, plan.spec, config.dataset
    labels = record_labels(case.faults)
    labels.update(record_labels_of(config, plan, ias))
    # float32 keeps ~7 digits: store the fluctuation about the nominal (kinematic)
    # carrier speed, which float64 keeps, so the vibratory part is not rounded away.
    nominal = 2 * np.pi * sim.characteristic_frequencies(
        case.gearbox, case.bearing, case.operating).carrier
    out = {
        "index": plan.index,
        "signal": (ias["compound"] - nominal).astype(np.float32),
        "nominal_speed": nominal,
        "labels": labels,
        "operating": (case.operating.input_speed_rpm, case.operating.load_torque),
        "case": case.to_dict(),
        "seed": record_seed(ds.seed, plan.index),
        "unit": spec.unit,
        "effects_seed": spec.effects_seed,
        "reference_seed": spec.reference_seed,
        "encoder_seed": spec.encoder_seed,
        "reference_encoder_seed": spec.reference_encoder_seed,
    }
    if ds.reference:
        out["reference"] = (ias["reference"] - nominal).astype(np.float32)
    out["simulations"] = simulations
    out["seconds"] = seconds
    return out


def simulate_records(resolved: dict, indices, *, max_batch: int | None = None,
                     batched: bool = True) -> list[dict]:
    """Simulate records and their labels, every run of every record batched; never raises.

    The runs of all the records (compound, singles, twins, references) go through
    :func:`sim.batch.simulate_batch` together, in batches of ``max_batch`` (its default
    when None); a batched run equals the one :func:`sim.simulate` gives, bit for bit, so
    the records do not depend on how they were batched. ``batched=False`` runs each
    alone through :func:`sim.simulate` (the single-record kernel). A healthy run two
    records need is simulated once. Each record's ``seconds`` is the time of the whole
    call shared by its simulations.

    Returns
    -------
    list of dict
        One per index, in order: :func:`simulate_record`'s record, or ``index`` and
        ``error`` for a record that failed (the others unaffected).
    """
    prepare_process()
    start = time.perf_counter()
    out: dict[int, dict] = {}
    try:
        from sim.batch import MAX_BATCH, simulate_batch

        config = _config(resolved)
    except Exception as err:
        return [_error(i, err) for i in indices]
    plans = []
    for index in indices:
        try:
            plans.append(plan_record(config, index))
        except Exception as err:  # reported, retried, never stored as data
            out[index] = _error(index, err)
    # Deterministic healthy runs two records share are simulated once.
    cases, slot, owner = [], {}, {}
    for plan in plans:
        for role, case in plan.runs.items():
            key = _healthy_key(case) if not case.faults else None
            if key is not None and key in owner:
                slot[(plan.index, role)] = owner[key]
                continue
            slot[(plan.index, role)] = len(cases)
            if key is not None:
                owner[key] = len(cases)
            cases.append(case)
    try:
        if batched:
            results = simulate_batch(cases, max_batch=max_batch or MAX_BATCH) if cases else []
        else:
            results = [_alone(case) for case in cases]
    except Exception:
        # a run that cannot start (its statics, its step refused) fails the whole batched
        # call: each run again alone, bit for bit the same, so that only the records
        # needing that run fail
        results = [_alone(case) for case in cases]
    elapsed = time.perf_counter() - start
    first_use = {}
    for plan in plans:
        try:
            ias, simulated = {}, 0
            for role in plan.runs:
                k = slot[(plan.index, role)]
                if isinstance(results[k], Exception):
                    raise results[k]
                ias[role] = results[k].carrier_ias
                if first_use.setdefault(k, plan.index) == plan.index:
                    simulated += 1
                if role != "compound" and not plan.runs[role].faults:
                    _remember(plan.runs[role], ias[role])
            ias.update(plan.cached)
            for role, target in plan.alias.items():
                ias[role] = ias[target]
            if not plan.case.faults:
                _remember(plan.case, ias["compound"])
            seconds = elapsed * simulated / max(len(cases), 1)
            out[plan.index] = assemble_record(config, plan, ias, simulated, seconds)
        except Exception as err:
            out[plan.index] = _error(plan.index, err)
    return [out[i] for i in indices]


def _alone(case):
    """One run through the single-record kernel: its result, or the error it raised (a
    SimulationError, or a run refused before it starts)."""
    import sim

    try:
        return sim.simulate(case)
    except Exception as err:  # the records needing this run fail; the others go on
        return err


def _error(index: int, err: Exception) -> dict:
    return {"index": index, "error": f"{type(err).__name__}: {err}",
            "traceback": "".join(traceback.format_exception(err, limit=4))}


def simulate_record(resolved: dict, index: int) -> dict:
    """Simulate record ``index`` and its labels; never raises.

    Returns
    -------
    dict
        ``index``, ``signal`` (float32, the IAS minus ``nominal_speed``),
        ``nominal_speed`` [rad/s], ``labels`` (see
        :func:`datasets.labels.record_labels`, plus those of
        :func:`record_labels_of`), ``operating``, ``case`` (every parameter,
        as a dict), ``seed``, ``unit``, the seeds ``effects_seed``,
        ``reference_seed``, ``encoder_seed``, ``reference_encoder_seed``,
        ``reference`` (float32, the healthy reference minus ``nominal_speed``;
        with ``dataset.reference`` only), ``simulations``, ``seconds``; or
        ``index`` and ``error`` (the reason) if it failed.
    """
    return simulate_records(resolved, [index])[0]
