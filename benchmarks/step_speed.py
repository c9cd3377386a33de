"""Records per CPU second: the IMEX step against today's batched RK4 (issue 42).

Run ``python benchmarks/step_speed.py [--dataset benchmark_schema2_1 benchmark]
[--records N] [--duration S] [--repeats R] [--chunk K]``.

On one core (the process pins itself to its first allowed CPU, and every thread pool to
one thread), each dataset's first ``--records`` records with their labels are made by
:func:`datasets.worker.simulate_records`, ``--chunk`` records a task (the batched
integrator, :mod:`sim.batch`), twice: with ``signal.integrator=rk4`` (today's path, the
reference) and with ``signal.integrator=imex`` (:mod:`sim.imex`). The two take turns,
``--repeats`` times, on the same records (both compiled first). Printed per dataset: the
median CPU seconds of each, the records per CPU second, their ratio, the ratio repeat by
repeat and its median (the figure held to the issue's target: at least 2), the
projection to 10,000 records on 2 cores (the CPU time a record takes, times 10,000, over
2), and how far the IMEX records stand from the RK4 ones: the largest
relative difference of a record's vibratory RMS and of its 12 strongest spectral lines
[dB] (the equality the issue asks, over these records; ``docs/SPEED.md`` holds the full
table).

``benchmark_schema2_1`` is the schema-2.1 benchmark's records (realistic effects, 3.2 s
by default); ``benchmark`` schema 1's (the ideal model). ``--duration`` shortens both.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run as a script, benchmarks/ is sys.path[0], not the root
    sys.path.insert(0, str(ROOT))

# one thread in every pool, before NumPy, SciPy or numba load theirs
from benchmarks.support.one_thread import pin_to_first_core  # noqa: E402

# isort: split
import argparse  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import scipy.signal  # noqa: E402

TARGET = 2.0
"""The issue's target: at least this many times today's batched records per CPU second."""
PROJECTED_RECORDS, CORES = 10_000, 2


def resolved_config(dataset: str, integrator: str, duration: float | None,
                    output: Path) -> dict:
    """``dataset``'s resolved config with ``signal.integrator``, records of ``duration`` s
    (the dataset's own where None)."""
    from hydra import compose, initialize_config_dir

    from datasets.schema import load_config
    from sim.config_files import config_dir

    overrides = [f"dataset={dataset}", f"++signal.integrator={integrator}",
                 "executor=serial", f"dataset.output={output}"]
    if duration is not None:
        overrides.append(f"signal.duration={duration}")
    with initialize_config_dir(config_dir=str(config_dir()), version_base="1.3"):
        cfg = compose(config_name="generate", overrides=overrides)
    return load_config(cfg).resolved


def make(resolved: dict, indices: list[int], chunk: int) -> list[dict]:
    """The records, ``chunk`` a task, batched."""
    from datasets.worker import clear_caches, simulate_records

    out = []
    for k in range(0, len(indices), chunk):
        clear_caches()
        out += simulate_records(resolved, indices[k:k + chunk], batched=True, max_batch=256)
    return out


def record_difference(ref: np.ndarray, test: np.ndarray, fs: float, top: int = 12):
    """Relative difference of the vibratory RMS, and the largest level difference [dB]
    over the reference's ``top`` strongest Welch lines."""
    a, b = ref - ref.mean(), test - test.mean()
    f, p_ref = scipy.signal.welch(a, fs, nperseg=min(a.size, 2048))
    _, p_test = scipy.signal.welch(b, fs, nperseg=min(b.size, 2048))
    peaks, _ = scipy.signal.find_peaks(10 * np.log10(p_ref), prominence=6.0)
    best = peaks[np.argsort(-p_ref[peaks])[:top]]
    return float(np.std(b) / np.std(a) - 1), float(np.abs(10 * np.log10(p_test[best]
                                                                        / p_ref[best])).max())


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", nargs="+", default=["benchmark_schema2_1", "benchmark"])
    parser.add_argument("--records", type=int, default=8)
    parser.add_argument("--duration", type=float, default=None, help="record length [s]")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--chunk", type=int, default=8, help="records a task (batched)")
    args = parser.parse_args(argv)
    if args.records < 1 or args.repeats < 1 or args.chunk < 1 or (
            args.duration is not None and args.duration <= 0):
        parser.error("--records, --repeats, --chunk: integers >= 1; --duration: > 0 s")
    pin_to_first_core()

    from datasets.worker import warm_up

    warm_up()
    indices = list(range(args.records))
    worst = np.inf
    for dataset in args.dataset:
        with tempfile.TemporaryDirectory() as tmp:
            configs = {name: resolved_config(dataset, name, args.duration, Path(tmp) / "d.h5")
                       for name in ("rk4", "imex")}
        records = {name: make(cfg, indices, args.chunk) for name, cfg in configs.items()}
        fs = float(configs["rk4"]["signal"].get("fs", 5120.0))
        rms, lines = [], []
        for a, b in zip(records["rk4"], records["imex"], strict=True):
            if "error" in a or "error" in b:
                raise SystemExit(f"record {a['index']}: {a.get('error') or b.get('error')}")
            r, d = record_difference(a["signal"], b["signal"], fs)
            rms.append(abs(r))
            lines.append(d)
        seconds = {name: [] for name in configs}
        for _ in range(args.repeats):
            for name, cfg in configs.items():
                start = time.process_time()
                make(cfg, indices, args.chunk)
                seconds[name].append(time.process_time() - start)
        duration = configs["rk4"]["signal"].get("duration")
        print(f"\n{dataset}: {args.records} records of {duration} s, {args.chunk} a task, "
              f"{args.repeats} repeats, one core, CPU seconds\n")
        print("| integrator | s (median) | records / CPU s | x rk4 | 10,000 records on 2 "
              "cores |")
        print("|---|---:|---:|---:|---:|")
        base = float(np.median(seconds["rk4"]))
        for name in configs:
            t = float(np.median(seconds[name]))
            hours = t / args.records * PROJECTED_RECORDS / CORES / 3600
            print(f"| {name} | {t:.2f} | {args.records / t:.3f} | {base / t:.2f} "
                  f"| {hours:.2f} h |")
        # each repeat's two runs stand side by side in time, so their ratio sees the
        # shared machine's load alike; the median of those ratios is the figure
        paired = np.array(seconds["rk4"]) / np.array(seconds["imex"])
        ratio = float(np.median(paired))
        worst = min(worst, ratio)
        print(f"\nimex / rk4 records per CPU second, repeat by repeat: "
              f"{', '.join(f'{r:.2f}' for r in paired)}; median {ratio:.2f}")
        print(f"\nimex against rk4, over these records: vibratory RMS within "
              f"{100 * max(rms):.3f} %, the 12 strongest lines within {max(lines):.3f} dB")
    print(f"\nimex: at least {worst:.2f} x rk4's records per CPU second (target >= "
          f"{TARGET:g}: {'met' if worst >= TARGET else 'not met'})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
