"""The network's candidate recipes side by side, on validation records only.

``python benchmarks/recipe_choice.py --out DIR NAME=RUN/results.json ...``

Each file is a ``benchmarks/diagnosis.py --on-validation --methods cnn`` run of one
candidate's checkpoint (trained on one fold's training units, scored on that fold's
validation units at every SNR of the definition). The figure a choice is made on is the
held-out exact match on validation: each kind's threshold fitted on one half of the
validation units and scored on the other, and the other way round (the row's
``threshold_check``, :func:`benchmarks.support.thresholds.threshold_check`), so that
neither thresholds nor scores see the same units. Per candidate: that figure at each
SNR and its mean over them. Writes ``recipe_choice.md``, ``recipe_choice.json`` and
``recipe_choice.png`` into ``--out``.

Refused, before anything is written: a file scored on test records (nothing is chosen
on them), a row without its ``threshold_check``, and candidates scored at other SNRs or
on other numbers of validation records.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.support.report import snr_cell as row_snr_cell  # noqa: E402


def snr_cell(snr: float) -> str:
    return row_snr_cell({"snr_db": snr})


def candidate_figures(path, criterion: str = "accuracy") -> dict:
    """``{snr: held-out exact match}`` of a run's CNN rows, and their record count.

    Raises
    ------
    ValueError
        Rows scored on test, or without their ``threshold_check``, or no CNN row.
    """
    rows = [r for r in json.loads(Path(path).read_text()) if r["method"] == "cnn"]
    if not rows:
        raise ValueError(f"{path}: no cnn row (accepted a diagnosis.py --methods cnn run)")
    by_snr, counts = {}, set()
    for r in rows:
        if r.get("scored_on") != "validation":
            raise ValueError(f"{path}: its rows are scored on {r.get('scored_on')!r} "
                             "records: accepted a run with --on-validation (no choice is "
                             "made on test records)")
        check = r.get("threshold_check")
        if not check:
            raise ValueError(f"{path}: the {r['split']} row at {r['snr_db']} dB has no "
                             "threshold_check (accepted a run of a checkpoint with its "
                             "validation records)")
        by_snr[float(r["snr_db"])] = float(check["exact_match"][criterion])
        counts.add(int(r["n_test"]))
    return {"by_snr": by_snr, "n_validation": counts.pop() if len(counts) == 1 else None}


def parse_candidate(text: str) -> tuple[str, str]:
    """``NAME=FILE`` -> (name, file)."""
    name, sep, path = text.partition("=")
    if not sep or not name or not path:
        raise ValueError(f"{text!r}: accepted NAME=RUN/results.json")
    return name, path


def table(result: dict) -> str:
    snrs = result["snrs"]
    head = "| candidate | " + " | ".join(snr_cell(s) for s in snrs) + " | mean |"
    lines = [head, "|---|" + "---:|" * (len(snrs) + 1)]
    for name, c in result["candidates"].items():
        mark = " **(best)**" if name == result["best"] else ""
        lines.append(f"| {name}{mark} | " + " | ".join(
            f"{c['by_snr'][str(s)]:.3f}" for s in snrs) + f" | {c['mean']:.3f} |")
    return "\n".join(lines)


def figure(result: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    snrs = result["snrs"]
    x = np.arange(len(snrs))
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, c in result["candidates"].items():
        ax.plot(x, [c["by_snr"][str(s)] for s in snrs], marker="o",
                lw=2.5 if name == result["best"] else 1.2, label=f"{name} ({c['mean']:.3f})")
    ax.set_xticks(x, [snr_cell(s) for s in snrs])
    ax.set_xlabel("SNR [dB] on the noise axis of record")
    ax.set_ylabel("held-out exact match on validation")
    ax.set_title("Candidate recipes, on validation units only")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("candidates", nargs="+", metavar="NAME=RESULTS",
                        help="a candidate's name and its diagnosis.py --on-validation "
                             "results.json")
    parser.add_argument("--out", required=True)
    parser.add_argument("--criterion", choices=("accuracy", "f1"), default="accuracy",
                        help="the thresholds' criterion whose held-out exact match is read "
                             "(the benchmark's: accuracy)")
    args = parser.parse_args(argv)
    candidates = {}
    try:
        for text in args.candidates:
            name, path = parse_candidate(text)
            if not Path(path).is_file():
                raise ValueError(f"{path}: no such file (a diagnosis.py run's results.json)")
            candidates[name] = candidate_figures(path, args.criterion)
        first = next(iter(candidates.values()))
        for name, c in candidates.items():
            if set(c["by_snr"]) != set(first["by_snr"]) or c["n_validation"] != first[
                    "n_validation"]:
                raise ValueError(f"{name}: scored at {sorted(c['by_snr'])} dB on "
                                 f"{c['n_validation']} records, the first candidate at "
                                 f"{sorted(first['by_snr'])} on {first['n_validation']}: "
                                 "accepted candidates read alike")
    except ValueError as err:
        parser.error(str(err))
    snrs = sorted(first["by_snr"], key=lambda s: -s)
    result = {"criterion": f"held-out exact match on validation ({args.criterion} "
                           "thresholds, halves by unit)",
              "n_validation": first["n_validation"], "snrs": snrs, "candidates": {}}
    for name, c in candidates.items():
        result["candidates"][name] = {"by_snr": {str(s): c["by_snr"][s] for s in snrs},
                                      "mean": float(np.mean([c["by_snr"][s] for s in snrs]))}
    result["best"] = max(result["candidates"], key=lambda n: result["candidates"][n]["mean"])
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    text = table(result)
    (out / "recipe_choice.md").write_text(text + "\n")
    (out / "recipe_choice.json").write_text(json.dumps(result, indent=1))
    figure(result, out / "recipe_choice.png")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
