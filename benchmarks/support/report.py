"""The benchmark's results as a reader sees them: the Markdown tables and the figure.

:func:`table` and :func:`figure` turn the rows of ``results.json`` (one per method,
split and SNR; :mod:`benchmarks.diagnosis`) into ``results.md`` and
``accuracy_vs_snr.png``; ``benchmarks/merge_results.py`` and
``benchmarks/seed_spread.py`` draw theirs with the same pieces, so that every published
table regenerates from its JSON byte for byte (``tests/test_published_tables.py``).
"""

from __future__ import annotations

import math
from pathlib import Path


def snr_heading(rows) -> str:
    """What the rows' SNRs are in: dB re each record's power, or re the healthy gearbox's."""
    on_healthy = rows and rows[0].get("noise_on") == "healthy"
    return "SNR [dB re the healthy gearbox]" if on_healthy else "SNR [dB]"


def snr_cell(row) -> str:
    """A row's SNR as its table cell: ``clean`` or the dB figure."""
    return "clean" if math.isinf(row["snr_db"]) else f"{row['snr_db']:g}"


def table(rows) -> str:
    scored = "validation" if rows and rows[0].get("scored_on") == "validation" else "test"
    lines = [f"| split | method | {snr_heading(rows)} | exact match | macro-F1 | "
             f"contribution MAE | ms / record | {scored} records |",
             "|---|---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['split']} | {r['method']} | {snr_cell(r)} | {r['exact_match']:.3f} | "
                     f"{r['macro_f1']:.3f} | {r['contribution_mae']:.3f} | "
                     f"{r['seconds_per_record'] * 1e3:.1f} | {r['n_test']} |")
    lines += compound_table(rows)
    lines += contribution_table(rows)
    lines += calibration_table(rows)
    fitted = baselines_fitted(rows)
    criteria = {}
    for r in rows:
        if r.get("threshold"):
            criteria.setdefault(r["threshold"], set()).add(r["method"])
    if fitted or criteria:
        lines.append("")
    if fitted:
        lines.append(f"The baselines were fitted {fitted}.")
    if criteria:
        lines.append("Each kind's threshold maximises: " + "; ".join(
            f"{c} ({', '.join(sorted(m))})" for c, m in sorted(criteria.items())) + ".")
    return "\n".join(lines)


def compound_table(rows) -> list[str]:
    """Lines of a table of the exact match beside a same-part compound and without one."""
    rows = [r for r in rows if r.get("by_compound")]
    if not rows:
        return []
    lines = ["", f"| split | method | {snr_heading(rows)} | exact match, records holding a "
             "waviness and a spall of the same part | the other records |",
             "|---|---|---:|---:|---:|"]
    for r in rows:
        cells = [f"{g['exact_match']:.3f} ({g['records']})" if g["records"] else "-"
                 for g in (r["by_compound"]["same_part"], r["by_compound"]["other"])]
        lines.append(f"| {r['split']} | {r['method']} | {snr_cell(r)} | {cells[0]} | {cells[1]} |")
    return lines


def contribution_table(rows) -> list[str]:
    """Lines of a table of the contribution MAE over compounds, by their interaction."""
    rows = [r for r in rows if r.get("by_interaction")]
    if not rows:
        return []
    lines = ["", f"| split | method | {snr_heading(rows)} | contribution MAE, compounds | "
             "faults superposing (interaction < 0.1) | faults interacting |",
             "|---|---|---:|---:|---:|---:|"]

    def cell(group) -> str:
        return f"{group['contribution_mae']:.3f} ({group['records']})" if group["records"] \
            else "-"
    for r in rows:
        groups = r["by_interaction"]
        lines.append(f"| {r['split']} | {r['method']} | {snr_cell(r)} | "
                     f"{r['contribution_mae_compound']:.3f} | {cell(groups['superposing'])} | "
                     f"{cell(groups['interacting'])} |")
    return lines


def calibration_table(rows) -> list[str]:
    """Lines of a table of the CNN's calibration before and after temperature scaling."""
    rows = [r for r in rows if r.get("calibration")]
    if not rows:
        return []
    lines = ["", f"| split | method | {snr_heading(rows)} | ECE | ECE, temperature-scaled | "
             "temperature | Brier | Brier, scaled |", "|---|---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        c = r["calibration"]
        lines.append(f"| {r['split']} | {r['method']} | {snr_cell(r)} | {c['ece']['before']:.3f} "
                     f"| {c['ece']['after']:.3f} | {c['temperature']:.3g} | "
                     f"{c['brier']['before']:.3f} | {c['brier']['after']:.3f} |")
    return lines


def baselines_fitted(rows) -> str | None:
    """How the rows' baselines were fitted, in words; None when no row says."""
    fits = {(r["fit_snr_db"] == r["snr_db"], math.isinf(r["fit_snr_db"])) for r in rows
            if r["method"] != "cnn" and r.get("fit_snr_db") is not None}
    if fits and all(same for same, _ in fits):
        return "at each row's SNR, on the fit records with noise of their own (matched)"
    if fits and all(clean for _, clean in fits):
        return "on the clean fit records"
    return None


def split_panels(splits):
    """A figure of one panel per split, side by side, sharing the y axis: ``(fig, axes)``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(splits), figsize=(6.5 * len(splits) ** 0.5 + 1, 4),
                             sharey=True, squeeze=False)
    return fig, axes[0]


def split_title(split: str) -> str:
    """A panel's title: "split by unit", "split by operating condition", ..."""
    return f"split by {'operating condition' if split == 'operating' else split}"


def figure(rows, path: Path) -> None:
    """Exact match against SNR, one panel per split (dotted: clean)."""
    import matplotlib.pyplot as plt

    splits = list(dict.fromkeys(r["split"] for r in rows)) or ["-"]
    fig, axes = split_panels(splits)
    for ax, split in zip(axes, splits, strict=True):
        for name in sorted({r["method"] for r in rows}):
            pts = [(r["snr_db"], r["exact_match"]) for r in rows
                   if r["method"] == name and r["split"] == split]
            if not pts:
                continue
            finite = sorted((s, a) for s, a in pts if not math.isinf(s))
            clean = [a for s, a in pts if math.isinf(s)]
            line, = ax.plot([s for s, _ in finite], [a for _, a in finite], "o-", label=name)
            if clean:
                ax.axhline(clean[0], color=line.get_color(), ls=":", lw=1)
        ax.set_title(split_title(split) if len(splits) > 1 else "")
        ax.set_xlabel(f"{snr_heading(rows)} (dotted: clean)")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:  # a run with no rows draws empty axes
            ax.legend()
    axes[0].set_ylabel("compound-type exact-match accuracy")
    axes[0].set_ylim(0, 1.02)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
