"""A train.py run made ready to commit: ``python benchmarks/publish_run.py RUN DEST``.

Writes into ``DEST`` the run's network without its training state
(``checkpoints/best.pt``, :func:`models.learned.checkpoint.publish_checkpoint`), the
split it was trained on (``splits.json``, which ``benchmarks/diagnosis.py`` reads
beside a checkpoint to find its test records), what it measured (``test_metrics.json``,
``metrics.csv``) and its curves (``curves.png``). The benchmark of record scores the
published network, so that its rows' sha256 are those of the committed files.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from models.learned.checkpoint import publish_checkpoint  # noqa: E402

#: What is copied as it is, beside the network: the split (needed) and the records of
#: the training (shown where the run made them).
NEEDED = ("splits.json", "test_metrics.json")
SHOWN = ("metrics.csv", "curves.png")


def publish_run(run: Path, dest: Path) -> Path:
    """``run``'s best network and what reads and describes it, under ``dest``; the
    checkpoint is written last, so that a stopped publication is made again in full.

    Raises
    ------
    FileNotFoundError
        A run without its ``checkpoints/best.pt`` or one of :data:`NEEDED`.
    """
    run, dest = Path(run), Path(dest)
    missing = [name for name in ("checkpoints/best.pt", *NEEDED) if not (run / name).is_file()]
    if missing:
        raise FileNotFoundError(f"{run}: no {', '.join(missing)} (accepted a finished "
                                "train.py run's directory)")
    (dest / "checkpoints").mkdir(parents=True, exist_ok=True)
    for name in NEEDED + tuple(n for n in SHOWN if (run / n).is_file()):
        shutil.copyfile(run / name, dest / name)
    return publish_checkpoint(run / "checkpoints" / "best.pt", dest / "checkpoints" / "best.pt")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="a finished train.py run's directory")
    parser.add_argument("dest", help="the directory to write (e.g. under docs/benchmark/)")
    args = parser.parse_args(argv)
    try:
        path = publish_run(Path(args.run), Path(args.dest))
    except (FileNotFoundError, ValueError) as err:
        parser.error(str(err))
    print(f"{path}: {path.stat().st_size / 1e6:.1f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
