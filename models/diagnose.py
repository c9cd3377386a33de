"""``python -m models.diagnose FILE [options]``: the command of :mod:`models.recordings.diagnose`.

The command keeps this path, the one the README and the docs name; its code, and
everything this module offers (``diagnose_file``, ``main``, ...), is
:mod:`models.recordings.diagnose`'s.
"""

import sys

from models.recordings.diagnose import *  # noqa: F403
from models.recordings.diagnose import __all__, main  # noqa: F401

if __name__ == "__main__":
    sys.exit(main())
