"""The error of bad input to the commands, below every subpackage that raises it.

:mod:`models.recordings` (reading a file, the options of ``python -m models.diagnose``
and ``python -m models.predict``) and :mod:`models.classical.line_test` (a band or a
prewhitening out of range) both raise it, so it lives here, under both.
"""

__all__ = ["InputError"]


class InputError(ValueError):
    """Bad input: the message names what is wrong (exit status 2)."""
