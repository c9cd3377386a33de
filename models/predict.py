"""``python -m models.predict FILE --checkpoint CKPT``: the command of
:mod:`models.recordings.predict`.

The command keeps this path, the one the README and the docs name; its code, and
everything this module offers (``predict_file``, ``main``, ...), is
:mod:`models.recordings.predict`'s.
"""

import sys

from models.recordings.predict import *  # noqa: F403
from models.recordings.predict import __all__, main  # noqa: F401

if __name__ == "__main__":
    sys.exit(main())
