"""Deprecated path of :mod:`models.learned.checkpoint` (until the next release)."""

from models._deprecated import moved

_module = moved("models.checkpoint", "models.learned.checkpoint")

if __name__ == "__main__":  # python -m models.checkpoint, as before
    raise SystemExit(_module.main())
