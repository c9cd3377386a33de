"""Drawing record i: a pure function of (dataset seed, i).

Each record has its own random stream, ``SeedSequence(seed, spawn_key=(i,))``,
so a record does not depend on which worker draws it, in what order, or on
how many records come before it: serial, pool and Dask runs agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import sim

from .presets import PAPER_CASES


def record_generator(seed: int, index: int) -> np.random.Generator:
    """The random stream of record ``index`` of a dataset with seed ``seed``."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))


def record_seed(seed: int, index: int) -> int:
    """A 64-bit summary of record index's stream, stored with the record."""
    return int(np.random.SeedSequence(seed, spawn_key=(index,)).generate_state(1, np.uint64)[0])


@dataclass(frozen=True)
class RecordSpec:
    """What record ``index`` is: its operating condition and faults."""

    index: int
    operating: sim.Operating
    faults: tuple[sim.Fault, ...]

    def case(self, config) -> sim.Case:
        """The record's :class:`sim.Case` under a :class:`GenerateConfig`."""
        base = config.base_case()
        return sim.Case(gearbox=base.gearbox, bearing=base.bearing, signal=base.signal,
                        operating=self.operating, faults=self.faults,
                        name=f"record{self.index}")


def _uniform(rng, values, levels):
    lo, hi = (float(v) for v in values)
    if levels > 0:
        grid = np.linspace(lo, hi, levels) if levels > 1 else np.array([0.5 * (lo + hi)])
        return float(grid[rng.integers(grid.size)])
    return float(rng.uniform(lo, hi))


def draw_record(config, index: int) -> RecordSpec:
    """Draw record ``index`` of a dataset (see :class:`datasets.schema.FaultSpace`)."""
    ds = config.dataset
    rng = record_generator(ds.seed, index)
    op_space = config.operating
    operating = sim.Operating(
        input_speed_rpm=_uniform(rng, op_space.input_speed_rpm, op_space.levels),
        load_torque=_uniform(rng, op_space.load_torque, op_space.levels))
    space = ds.faults
    n_planets = int(config.physics["gearbox"].get("n_planets", sim.Gearbox().n_planets))
    planets = list(space.planets) if space.planets else list(range(n_planets))
    if space.presets:
        name = space.presets[rng.integers(len(space.presets))]
        kinds = list(PAPER_CASES.get(name, ()))
        same_bearing = True
    else:
        weights = np.asarray(space.n_faults_weights, float)
        n_faults = int(rng.choice(weights.size, p=weights / weights.sum()))
        kw = np.ones(len(space.kinds)) if space.kind_weights is None \
            else np.asarray(space.kind_weights, float)
        while True:  # FaultSpace checked that n_faults kinds can avoid every excluded pair
            picked = rng.choice(len(space.kinds), size=n_faults, replace=False, p=kw / kw.sum())
            kinds = [space.kinds[k] for k in sorted(picked)]
            if space.allowed(kinds):
                break
        same_bearing = space.same_bearing
    shared_planet = int(planets[rng.integers(len(planets))])
    sev = ds.severity
    faults = []
    for kind in sorted(kinds, key=sim.FAULT_KINDS.index):
        planet = shared_planet if same_bearing else int(planets[rng.integers(len(planets))])
        if kind.startswith("distributed"):
            lo, hi = (int(v) for v in sev.waviness_order)
            if kind == "distributed_ball":
                # A ball touches both races at opposite points: odd orders (shapes of
                # constant diameter) excite nothing, so balls draw even orders only.
                order = 2 * int(rng.integers((lo + 1) // 2, hi // 2 + 1))
            else:
                order = int(rng.integers(lo, hi + 1))
            faults.append(sim.Fault(kind, planet=planet, order=order,
                                    amplitude=float(rng.uniform(*sev.waviness_amplitude))))
        else:
            faults.append(sim.Fault(kind, planet=planet,
                                    position_deg=float(rng.uniform(*sev.spall_position_deg)),
                                    width=float(rng.uniform(*sev.spall_width)),
                                    depth=float(rng.uniform(*sev.spall_depth)),
                                    edge_fraction=float(sev.spall_edge_fraction)))
    return RecordSpec(index=index, operating=operating, faults=tuple(faults))
