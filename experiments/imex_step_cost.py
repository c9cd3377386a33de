"""Where does the batched IMEX step's time go, and what does it bound (issue 42)?

The IMEX step (:mod:`sim.batch_imex`) evaluates the right-hand side 4 times a step, as
RK4 does, at a step 3.3 times as long; the rest of its work (the stages' sums of a dense
tableau, one Newton step per planet per implicit stage, the contacts' tangent stiffness)
is its own. This probe times the kernel as committed against copies of it with one part
left out (their records are wrong; only their time is read), on the batch the generator
integrates for ``--records`` schema-2.1 benchmark records (each compound's runs of its
faults alone included), beside batched RK4 at its own step, in turns, medians of
``--repeats``:

- ``no_newton_rhs``: the 3 implicit stages' right-hand sides left out (what remains is
  one right-hand side and the IMEX step's own work);
- ``no_solve``, ``no_stiffness``, ``no_newton``: the 4 x 4 factors and solves, the tangent
  stiffness, the whole per-planet Newton step left out.

Printed: microseconds a step, the right-hand side's cost (RK4's step over 4), the IMEX
step's own work (the step less 4 right-hand sides) against one RK4 step, and the bound
it sets: with no work of its own the IMEX kernel would be 3.33 times RK4's records per
CPU second, and through the generator ``(K + S) / (K / 3.33 + S)`` with ``K`` RK4's
kernel and ``S`` the shared assembly, both per record (``--shared`` as a share of RK4's
record, 0.08 measured in docs/SPEED.md's profile).

``python experiments/imex_step_cost.py [--records 8] [--steps 8000] [--repeats 5]``
"""

from __future__ import annotations

import argparse
import inspect
import re
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.support.one_thread import pin_to_first_core  # noqa: E402

# isort: split
import numpy as np  # noqa: E402

NEWTON_RHS = re.compile(r"^( {24})batch_accelerations\(.*?\)$", re.M | re.S)
"""The implicit stages' right-hand sides (the stage-0 one stands less indented)."""
LEFT_OUT = {  # variant: (text of sim.batch_imex.batch_imex, what replaces it)
    "no_newton_rhs": (NEWTON_RHS, r"\1pass"),
    "no_solve": (re.compile(r"_(factor|substitute)4_lanes\([^)]*\)"), "pass"),
    "no_stiffness": (re.compile(r"on_planet, fx, stiff\)"), "on_planet, fx, None)"),
    "no_newton": (re.compile(r"for p in range\(n_p\):  # each planet's Newton step"),
                  "for p in range(0):  # each planet's Newton step"),
}


def variants() -> dict:
    """The committed kernel and its copies with one part left out, compiled apart."""
    import numba

    import sim.batch_imex as module

    source = inspect.getsource(module.batch_imex).replace("@numba.njit(cache=True)\n", "")
    out = {"imex": module.batch_imex}
    for name, (old, new) in LEFT_OUT.items():
        changed, count = old.subn(new, source)
        if not count:
            raise SystemExit(f"{name}: sim.batch_imex.batch_imex no longer holds "
                             f"{old.pattern!r}")
        scope = dict(module.__dict__)
        exec(changed, scope)  # noqa: S102 - the kernel's own source, a part left out
        out[name] = numba.njit(scope["batch_imex"])
    return out


def generator_batch(n_records: int):
    """The runs the generator integrates together for the first ``n_records`` records of
    ``dataset=benchmark_schema2_1`` with ``signal.integrator=imex``."""
    import sim.batch as batch
    from benchmarks.step_speed import make, resolved_config

    caught = []
    integrate = batch._integrate
    batch._integrate = lambda runs: caught.append(runs) or integrate(runs)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            cfg = resolved_config("benchmark_schema2_1", "imex", None, Path(tmp) / "d.h5")
        make(cfg, list(range(n_records)), n_records)
    finally:
        batch._integrate = integrate
    return max(caught, key=len)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--records", type=int, default=8)
    parser.add_argument("--steps", type=int, default=8000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--shared", type=float, default=0.08,
                        help="the shared assembly, a share of an RK4 record's CPU time")
    args = parser.parse_args(argv)
    if args.records < 1 or args.steps < 1 or args.repeats < 1 or not 0 <= args.shared < 1:
        parser.error("--records, --steps, --repeats: integers >= 1; --shared: in [0, 1)")
    pin_to_first_core()
    import sim.batch as batch
    from sim.batch_imex import imex_lanes

    runs = generator_batch(args.records)
    arrays, lanes = batch.stack(runs), imex_lanes(runs)
    q0 = np.ascontiguousarray(np.stack([r.q0 for r in runs], axis=-1))
    kinds, dofs, _ = runs[0].recorders
    offsets = np.ascontiguousarray(np.stack([r.recorders[2] for r in runs], axis=-1))
    dt = runs[0].dt
    rk4_dt = dt * 3 / 10  # RK4's 10 steps a 5120 Hz sample against the IMEX step's 3

    kernels = {name: (lambda f: lambda m: f(q0.copy(), np.zeros_like(q0), 0.0, dt, m, kinds,
                                             dofs, offsets, arrays, lanes, 1))(fn)
               for name, fn in variants().items()}
    kernels["rk4"] = lambda m: batch.batch_rk4(q0.copy(), np.zeros_like(q0), 0.0, rk4_dt, m,
                                               kinds, dofs, offsets, arrays)
    for run in kernels.values():
        run(5)  # compiled before timing
    times = {name: [] for name in kernels}
    for _ in range(args.repeats):
        for name, run in kernels.items():
            start = time.process_time()
            run(args.steps)
            times[name].append((time.process_time() - start) / args.steps * 1e6)
    us = {name: float(np.median(t)) for name, t in times.items()}
    print(f"\n{len(runs)} runs a batch ({args.records} records), {args.steps} steps, "
          f"{args.repeats} repeats in turns, one core: microseconds a step (median)\n")
    print("| kernel | us / step |\n|---|---:|")
    for name, value in us.items():
        print(f"| {name} | {value:.1f} |")
    rhs = us["rk4"] / 4
    own = us["imex"] - 4 * rhs
    steps = 10 / 3
    kernel_ratio = steps * us["rk4"] / us["imex"]
    shared = args.shared / (1 - args.shared)  # S against RK4's kernel, per record
    print(f"\nright-hand side {rhs:.1f} us (RK4's step / 4); the IMEX step's own work "
          f"{own:.1f} us = {own / us['rk4']:.2f} of an RK4 step")
    print(f"kernel: {kernel_ratio:.2f} x RK4's records per CPU second; with no own work "
          f"{steps:.2f} x")
    through = (1 + shared) / (1 / kernel_ratio + shared)
    bound = (1 + shared) / (1 / steps + shared)
    # 2 x through the generator needs the IMEX kernel's record at most (1 + S) / 2 - S
    # of RK4's, i.e. a step of at most that times 10/3 RK4 steps
    own_needed = ((1 + shared) / 2 - shared) * steps * us["rk4"] - 4 * rhs
    print(f"through the generator (shared assembly {args.shared:.2f} of an RK4 record): "
          f"{through:.2f} x; with no own work at most {bound:.2f} x; 2 x needs the own "
          f"work at most {own_needed:.1f} us a step")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
