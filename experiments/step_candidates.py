"""How much longer a step could a reduced or implicit treatment of the races allow (issue 42)?

The RK4 step is bounded by the fastest modes of the linearised gearbox. This probe lists
them with what moves in each, and bounds what each candidate of issue 42 could gain:

- the modes with the planet bearings' races (inner and outer, each planet) condensed out
  statically (their masses dropped, their stiffness kept as a Schur complement): the
  fastest mode left bounds the step of a quasi-static race model, or of an implicit /
  IMEX step that treats the races alone implicitly; the shift of the modes below 2 kHz is
  what the condensation costs the records;
- the step that bound allows at RK4's margin of today (omega dt = 1.66), as a whole
  number of steps per output sample (the integrator's rule), and the ratio of steps.

``python experiments/step_candidates.py [--rpm 1000 --torque 300]``
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import sim  # noqa: E402
from sim.assembly import build_model  # noqa: E402
from sim.modal import solve_modes  # noqa: E402
from sim.static import jacobian, static_equilibrium  # noqa: E402

RK4_OMEGA_DT = 1.66
"""omega dt of today's default step on the fastest mode (sim/integrate.py)."""


def modes(case: sim.Case):
    """The full model's modes and those with the races condensed out, (full, condensed,
    names of the coordinates kept)."""
    model = build_model(case, "nonlinear")
    q = static_equilibrium(model, 0.0)
    k, _ = jacobian(model, 0.0, q)
    k = k - model.frame_stiffness
    names, m = list(model.names), np.asarray(model.masses)
    race = np.array([".inner." in n or ".outer." in n for n in names])
    keep = ~race
    condensed = k[np.ix_(keep, keep)] - k[np.ix_(keep, race)] @ np.linalg.solve(
        k[np.ix_(race, race)], k[np.ix_(race, keep)])
    kept = [n for n, x in zip(names, keep, strict=True) if x]
    return solve_modes(m, k, names), solve_modes(m[keep], condensed, kept), kept


def steps_per_sample(top_hz: float, fs: float) -> int:
    """The fewest whole steps per output sample that keep omega dt at most RK4's margin."""
    return math.ceil(2 * math.pi * top_hz / (RK4_OMEGA_DT * fs))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rpm", type=float, default=1000.0)
    parser.add_argument("--torque", type=float, default=300.0)
    args = parser.parse_args(argv)
    case = sim.Case(operating=sim.Operating(input_speed_rpm=args.rpm, load_torque=args.torque))
    full, condensed, _ = modes(case)
    fs = case.signal.fs  # the step divides its period a whole number of times
    f_full, f_cond = np.sort(full.frequencies), np.sort(condensed.frequencies)
    print(f"{len(f_full)} coordinates; the fastest modes [Hz]: {np.round(f_full[-14:])}")
    print(f"races condensed out ({len(f_cond)} left): the fastest {np.round(f_cond[-4:])}")
    low = [(a, b) for a, b in zip(f_full, f_cond, strict=False) if 1 < a < 2000]
    print(f"modes below 2 kHz shift by at most {max(abs(b - a) / a for a, b in low):.2%} "
          f"({len(low)} modes)")
    for name, top in (("today", f_full[-1]), ("races condensed", f_cond[-1])):
        q = steps_per_sample(top, fs)
        print(f"{name}: {q} steps per {fs:g} Hz sample (step {1e6 / (q * fs):.1f} us)")
    saved = steps_per_sample(f_full[-1], fs) / steps_per_sample(f_cond[-1], fs)
    print(f"steps saved: {saved:.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
