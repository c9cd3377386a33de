"""What a schema-2.1 record costs against a schema-2.0 and a schema-1 record with the same
labels.

Run ``python experiments/schema_cost.py [--records N] [--duration S] [--repeats R]``.

Schema 2 adds the realistic effects (``effects=realistic``: slip, ball spacing, per-ball
waviness, gravity, mesh contact loss, load and speed fluctuation), unit-to-unit variation
(``dataset.units``, ``dataset.tolerances``) and a healthy reference per record. Its
labels need, per record, the compound run, each fault alone and the label's healthy
twin (for two or more faults), and the reference: the same simulations whatever the
physics. So "at equal labels" the sides differ in the physics only:

``schema 2.1``
    ``dataset=small`` as shipped (schema 2.1's defaults: the effects that hold
    together, the ISO tolerance grade, per-unit and per-planet spreads);
``schema 2.0``
    ``dataset=archive/schema2_0``: schema 2.0's effects and tolerances, the same
    simulations per record;
``schema 1, equal labels``
    the same records and labels on the ideal model: ``effects=ideal``, ``dataset.units=0``
    and no tolerances, the reference and both contribution labels kept;
``schema 1 as generated``
    ``dataset=archive/schema1``: the ideal model and schema 1's labels only (no
    reference; a single-fault record needs no other run), for scale.

Each record is simulated by :func:`datasets.worker.simulate_record` in this process,
the sides in turn record by record (the same faults and conditions: record i's draws do
not depend on the schema-2 additions), ``--repeats`` times, the worker's cache of healthy
runs emptied before each (a generator meets each record once; the conditions are
continuous, so no healthy run serves two records); the model is compiled before any
timing. Printed: the median seconds per record of each side, the simulations per record
and the seconds per simulation, the ratio of schema 2.1's cost to schema 2.0's (issue
37's target: at most 1.1), the ratio of schema 2.1's cost to schema 1's at equal labels
(issue 28's target: at most 1.3), and that ratio's two factors: the physics
(seconds per simulation) and the simulations a record takes, in the sample and over
2,000 records of the config (it depends on the numbers of faults drawn). The loader's
encoder measurement is timed apart, per record (:func:`sim.encoder.measure` on a record
of the file's length).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run as a script, experiments/ is sys.path[0], not the root
    sys.path.insert(0, str(ROOT))

TARGET = 1.3
"""Issue 28's target: schema 2's cost per record at most this times schema 1's."""
TARGET_2_1 = 1.1
"""Issue 37's target: schema 2.1's cost per record at most this times schema 2.0's."""
IDEAL_TOLERANCES = ("mesh_stiffness", "support_stiffness", "contact_stiffness", "damping_ratio",
                    "clearance", "mass", "inertia", "pin_error_radial", "pin_error_tangential",
                    "eccentricity_sun", "eccentricity_planet", "eccentricity_ring")


def sides(duration: float, output: Path) -> dict[str, dict]:
    """The resolved config of each side (the generator's, as its workers get it)."""
    from hydra import compose, initialize_config_dir

    from datasets.schema import load_config
    from sim.config_files import config_dir

    common = [f"signal.duration={duration}", "executor=serial", "executor.progress=false"]
    overrides = {
        "schema 2.1": ["dataset=small"],
        "schema 2.0": ["dataset=archive/schema2_0"],
        "schema 1, equal labels": ["dataset=small", "effects=ideal", "dataset.units=0",
                                   *(f"dataset.tolerances.{t}=0.0" for t in IDEAL_TOLERANCES)],
        "schema 1 as generated": ["dataset=archive/schema1"],
    }
    out = {}
    with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
        for name, extra in overrides.items():
            cfg = compose(config_name="generate", overrides=[
                *extra, *common, f"dataset.output={output / f'side{len(out)}.h5'}"])
            out[name] = load_config(cfg).resolved
    return out


def simulations_per_record(configs: dict, n: int) -> tuple[float, float]:
    """The mean simulations a record takes, schema 2 and schema 1 at equal labels.

    From the numbers of faults of the first ``n`` records (no simulation): schema 2 runs
    the compound, the reference and, for two or more faults, each fault alone and the
    healthy twin; on the ideal model the twin and the reference are one run, and a
    healthy record is its own.
    """
    from datasets.sampling import draw_record
    from datasets.schema import load_config

    config = load_config(configs["schema 2.1"])
    faults = np.array([len(draw_record(config, i).faults) for i in range(n)])
    two = np.where(faults <= 1, 2, faults + 3)
    one = np.where(faults == 0, 1, np.where(faults == 1, 2, faults + 2))
    return float(two.mean()), float(one.mean())


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--records", type=int, default=12, help="records per side and repeat")
    parser.add_argument("--duration", type=float, default=1.6, help="record length [s]")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    if args.records < 1 or args.repeats < 1 or args.duration <= 0:
        parser.error("--records and --repeats: integers >= 1; --duration: > 0 s")

    import tempfile

    from datasets.worker import clear_caches, simulate_record, warm_up

    warm_up()
    with tempfile.TemporaryDirectory() as tmp:
        configs = sides(args.duration, Path(tmp))
    for resolved in configs.values():  # compile every path (effects on and off) first
        simulate_record(resolved, 0)
    seconds = {name: [] for name in configs}
    simulations = {name: [] for name in configs}
    for _ in range(args.repeats):
        for i in range(args.records):
            for name, resolved in configs.items():
                clear_caches()  # as a generator meets each record: nothing simulated yet
                start = time.perf_counter()
                result = simulate_record(resolved, i)
                seconds[name].append(time.perf_counter() - start)
                if "error" in result:
                    raise SystemExit(f"{name}, record {i}: {result['error']}")
                simulations[name].append(result["simulations"])
    per_record = {name: np.array(v).reshape(args.repeats, args.records).sum(axis=1)
                  / args.records for name, v in seconds.items()}
    per_simulation = {name: float(np.median(per_record[name])) / np.mean(simulations[name])
                      for name in configs}
    print(f"{args.records} records of {args.duration:g} s, {args.repeats} repeats, one core "
          "(dataset=small's faults and conditions)\n")
    print("| side | s / record (median of repeats) | simulations / record | s / simulation |")
    print("|---|---:|---:|---:|")
    for name in configs:
        print(f"| {name} | {np.median(per_record[name]):.3f} | "
              f"{np.mean(simulations[name]):.2f} | {per_simulation[name]:.3f} |")
    for against, target in (("schema 2.0", TARGET_2_1), ("schema 1, equal labels", TARGET)):
        ratios = per_record["schema 2.1"] / per_record[against]
        ratio = float(np.median(ratios))
        print(f"\nschema 2.1 / {against}: {ratio:.3f} (repeats "
              f"{', '.join(f'{r:.3f}' for r in ratios)}; target <= {target}: "
              f"{'met' if ratio <= target else 'not met'})")
    two, one = per_simulation["schema 2.1"], per_simulation["schema 1, equal labels"]
    population = simulations_per_record(configs, 2000)
    print(f"of which the physics (seconds per simulation): {two / one:.3f}; the simulations "
          f"a record takes: {np.mean(simulations['schema 2.1']):.2f} against "
          f"{np.mean(simulations['schema 1, equal labels']):.2f} in this sample, "
          f"{population[0]:.2f} against {population[1]:.2f} (ratio "
          f"{population[0] / population[1]:.3f}) over 2,000 records of the config")

    from sim.encoder import Encoder, measure

    x = simulate_record(configs["schema 2.1"], 0)
    ias = x["signal"].astype(float) + x["nominal_speed"]
    fs = float(configs["schema 2.1"]["signal"]["fs"])
    encoder = Encoder(**configs["schema 2.1"]["dataset"]["encoder"])
    times = []
    for seed in range(10):
        start = time.perf_counter()
        measure(ias, fs, encoder, rng=np.random.default_rng(seed))
        times.append(time.perf_counter() - start)
    print(f"the loader's encoder measurement: {1e3 * np.median(times):.1f} ms / record "
          "(median of 10)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
