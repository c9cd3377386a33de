"""sim.simulate and the batched path, today's code against an earlier commit's, in turns.

Run ``python experiments/simulate_against_commit.py COMMIT [--repeats N]``.

The earlier commit is checked out in a temporary git worktree; each side runs in its own
process pinned to one CPU (one thread for every pool), with its own numba cache, compiled
first; then the two take turns ``--repeats`` times. One turn times, in CPU seconds, a
1.6 s record (0.5 s settling, 5120 Hz) of the ideal gearbox, healthy and with a compound
of three faults, the same two with schema 2.0's effects on a unit with pin errors (what
both commits simulate alike), and ``sim.batch.simulate_batch`` on 8 such records. Printed:
each side's median and the ratio. The first case of a turn also carries the loading of
the compiled code from the cache.

Result (2026-12-24, against f9f5818, two runs of 5 and 3 turns): 0.64-0.86 on the single
record, 0.88-0.92 on the batch: the kernels without reference counting (issue 42).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

ONE_TURN = r'''
import json, time
from dataclasses import replace
import sim
from sim.batch import simulate_batch
fx = sim.Effects(slip_rms=0.01, ball_spacing_rms_deg=0.5, ball_waviness_phases=True,
                 ball_waviness_spread=0.1, gravity=True, mesh_contact_loss=True,
                 load_fluctuation_rms=0.02, speed_noise_rms=0.001)
gb = replace(sim.Gearbox(), pin_error_tangential=(2e-6, -1e-6, 0.0), eccentricity_sun=1.5e-6)
F = (sim.Fault("distributed_inner", planet=0, order=8, amplitude=2e-6),
     sim.Fault("localized_outer", planet=1, width=1.5e-3, depth=3e-5),
     sim.Fault("localized_ball", planet=2, width=1e-3, depth=2e-5))
sig = sim.Signal(duration=1.6, settle_time=0.5, fs=5120.0)
cases = {"ideal, healthy": sim.Case(signal=sig),
         "ideal, compound": sim.Case(signal=sig, faults=F),
         "schema-2.0 effects, healthy": sim.Case(signal=sig, gearbox=gb, effects=fx),
         "schema-2.0 effects, compound": sim.Case(signal=sig, gearbox=gb, effects=fx, faults=F)}
batch = [replace(c, effects=replace(c.effects, seed=k), name=f"b{k}")
         for k, c in enumerate([cases["schema-2.0 effects, compound"]] * 4
                               + [cases["schema-2.0 effects, healthy"]] * 4)]
out = {}
for name, case in cases.items():
    t = time.process_time(); sim.simulate(case); out[name] = time.process_time() - t
t = time.process_time(); simulate_batch(batch)
out["batch of 8, schema-2.0 effects"] = time.process_time() - t
print(json.dumps(out))
'''


def turn(tree: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), NUMBA_CACHE_DIR=str(tree / ".numba_turns"),
               OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    done = subprocess.run(["taskset", "-c", "0", sys.executable, "-c", ONE_TURN], cwd=tree,
                          env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("commit", help="the earlier commit")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "before"
        subprocess.run(["git", "worktree", "add", "-q", "--detach", str(old), args.commit],
                       cwd=ROOT, check=True)
        try:
            trees = {f"before ({args.commit[:7]})": old, "today": ROOT}
            for tree in trees.values():
                turn(tree)  # compile into each side's cache
            runs = {name: [] for name in trees}
            for _ in range(args.repeats):
                for name, tree in trees.items():
                    runs[name].append(turn(tree))
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(old)], cwd=ROOT,
                           check=False)
    before, today = runs.values()
    print(f"| case | before [CPU s] | today [CPU s] | today / before |  ({args.repeats} turns, "
          "medians)")
    print("|---|---:|---:|---:|")
    for case in today[0]:
        b = statistics.median(r[case] for r in before)
        a = statistics.median(r[case] for r in today)
        print(f"| {case} | {b:.3f} | {a:.3f} | {a / b:.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
