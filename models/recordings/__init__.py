"""Reading and diagnosing a user's recording.

- :mod:`~models.recordings.read`: one signal and what its file says about it
  (:func:`~models.recordings.read.read_recording`);
- :mod:`~models.recordings.setup`: the bearing, the shaft speed and the sampling rate
  the line test needs, from the options and the file;
- :mod:`~models.recordings.diagnose`: the line test of one recording
  (``python -m models.diagnose``, :func:`~models.recordings.diagnose.diagnose_file`),
  drawn by :mod:`~models.recordings.figure`;
- :mod:`~models.recordings.predict`: a recording through a trained classifier
  (``python -m models.predict``).

``models.recordings`` was the reader's module until the subpackages: its names
(``read_recording``, ``Recording``, ``InputError``, ...) still resolve here until the
next release, with a :class:`DeprecationWarning` naming :mod:`models.recordings.read`.
"""

import warnings
from importlib import import_module

_READ = ("FS_KEYS", "HZ_KEYS", "RPM_KEYS", "MIN_SAMPLES", "InputError", "Recording",
         "read_recording")
"""The public names of the old module ``models.recordings`` (now ``models.recordings.read``)."""


def __getattr__(name: str):
    if name in _READ:
        warnings.warn(f"models.recordings.{name} is deprecated and goes in the next release: "
                      f"import it from models.recordings.read", DeprecationWarning,
                      stacklevel=2)
        value = globals()[name] = getattr(import_module(".read", __name__), name)
        return value  # once: the next lookup finds it here
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
