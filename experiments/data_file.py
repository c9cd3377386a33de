"""The experiments' check of their data file, the product's: not an experiment itself.

:func:`check_data_file` runs :func:`datasets.file_check.check_dataset_file`, as
``benchmarks/diagnosis.py`` and ``train.py`` do before any work, and refuses a bad file
as they do: one line on stderr naming the file and what is wrong, exit code 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from datasets.file_check import DatasetFileError, check_dataset_file  # noqa: E402

EXIT_BAD_FILE = 2
"""The exit code of a command handed a file it cannot read (the product's)."""


def check_data_file(parser: argparse.ArgumentParser, path, option: str = "--data",
                    **check) -> str:
    """Check a data file before any work; return its schema version.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The experiment's parser: its ``prog`` begins the line.
    path : path-like
        The file ``option`` names.
    option : str
        The command-line option, for the message.
    **check
        Passed to :func:`datasets.file_check.check_dataset_file` (``references``).

    Raises
    ------
    SystemExit
        With :data:`EXIT_BAD_FILE`, after ``<prog>: error: <option> <path>: <what is
        wrong>; <what to do>`` on stderr, for a missing, truncated, corrupt or foreign
        file.
    """
    try:
        return check_dataset_file(path, **check)
    except (DatasetFileError, FileNotFoundError) as err:
        print(f"{parser.prog}: error: {option} {err}", file=sys.stderr)
        raise SystemExit(EXIT_BAD_FILE) from None
