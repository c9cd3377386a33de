"""Where the effects kernel's time goes: its entry, or the effects' arithmetic?

Run ``python experiments/effects_kernel_entry.py [--repeats N]``.

Issue 42 asks for the kernel with every schema-2 effect on within 1.3 times the ideal
kernel. This times :func:`sim.integrate.rk4` on 0.5 s of the default gearbox three ways,
in turns, ``--repeats`` times (medians of CPU time, one process): the ideal kernel
(``fx = None``), the effects kernel with every switch off on the same model (the ideal
model's arithmetic through the effects kernel's code), and the effects kernel with every
effect on (``benchmarks/sim_speed.py``'s ``EVERY_EFFECT`` on its ``UNIT``).

Result (2026-12-24, the 2-core machine): the effects kernel with every switch off cost
1.61 times the ideal kernel, with every effect on 1.605 times: the effects' own
arithmetic was nearly free, and the gap was entering the kernel, its reference counting
of the arrays it unpacks. Compiled without it (``_nrt=False``, sim/rhs.py): 1.06 and
1.17-1.21 times.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
for path in (ROOT, ROOT / "benchmarks"):
    if str(path) not in sys.path:
        sys.path.insert(0, str(path))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args(argv)

    from sim_speed import EVERY_EFFECT, UNIT

    import sim
    from sim.integrate import prepare, rk4
    from sim.rhs import EFFECTS_ARG, effect_arrays

    signal = sim.Signal(duration=0.5, settle_time=0.0)
    ideal = prepare(sim.Case(signal=signal))
    on = prepare(sim.Case(signal=signal, gearbox=UNIT, effects=EVERY_EFFECT))
    sides = {"ideal kernel": (ideal, ideal.args),
             "effects kernel, every switch off": (ideal, ideal.args[:EFFECTS_ARG]
                                                   + (effect_arrays(ideal.model),)),
             "effects kernel, every effect on": (on, on.args)}

    def timed(run, arrays):
        start = time.process_time()
        rk4(run.q0.copy(), np.zeros_like(run.q0), 0.0, run.dt, run.n_steps, *run.recorders,
            arrays)
        return time.process_time() - start

    for run, arrays in sides.values():  # compile or load first
        timed(run, arrays)
    times = {name: [] for name in sides}
    for _ in range(args.repeats):
        for name, (run, arrays) in sides.items():
            times[name].append(timed(run, arrays))
    base = statistics.median(times["ideal kernel"])
    for name, values in times.items():
        ratio = statistics.median(values) / base
        print(f"{name:34s} {statistics.median(values):.3f} s   x{ratio:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
