"""What a dataset file holds, for its writer and its readers: the schema versions, the
dtypes of its labels and record columns, and :func:`schema_version`.

The layout itself is described in :mod:`datasets.store` (the writer) and
``docs/DATASET.md`` (the card). The names are imported from here by both
:mod:`datasets.store` (which also offers them) and :mod:`datasets.file_check`, so the
check of a file and its writer and reader import one way.
"""

from __future__ import annotations

import numpy as np

from .labels import SEVERITY_FIELDS

SCHEMA_VERSION = "2.1"
SCHEMA2_VERSIONS = (SCHEMA_VERSION, "2.0")
"""Versions of schema 2's layout: 2.1 changed the physics and added config fields (the
effects that hold together, tolerance grades), not what a file holds, so a 2.0 file is
read, checked and reused (its config at the added fields' old values) as a 2.1 file."""
READABLE_VERSIONS = (*SCHEMA2_VERSIONS, "1.1")
"""Schema versions :func:`datasets.store.load_arrays` and :func:`datasets.splits.read_table`
read (a schema-1.1 file with the fields it has, see :func:`schema1_fields`)."""
LABEL_DTYPES = {"kinds": np.uint8, "class_id": np.int16, "contributions": np.float32,
                "interaction": np.float32, "contributions_coherence": np.float32,
                "planet": np.int8, **{name: np.float32 for name in SEVERITY_FIELDS}}
SCALAR_LABELS = ("class_id", "interaction")
"""Labels of one value per record, (n,); the others are (n, 6)."""
RECORD_COLUMNS = {"index": np.int64, "seed": np.uint64, "unit": np.int32,
                  "effects_seed": np.uint64, "reference_seed": np.uint64,
                  "encoder_seed": np.uint64, "reference_encoder_seed": np.uint64,
                  "nominal_speed": np.float64, "simulations": np.int16,
                  "seconds": np.float32}
"""``records/<name>`` columns and their dtypes (``records/case`` is a string)."""
SCHEMA2_DEFAULTS = {"unit": -1, "effects_seed": 0, "reference_seed": 0, "encoder_seed": 0,
                    "reference_encoder_seed": 0}
"""What :meth:`datasets.store.PartStore.write` assumes of a record that does not say (see
there)."""


class StoreError(RuntimeError):
    """The output cannot be written as asked (for instance, another config made it)."""


def schema_version(path, f) -> str:
    """The schema version of an open dataset file (an ``h5py.File``), if this package
    reads it.

    Raises
    ------
    StoreError
        Naming the file, its version and how to regenerate it, for a version not
        in :data:`READABLE_VERSIONS`.
    """
    found = f.attrs.get("schema_version")
    if isinstance(found, bytes):
        found = found.decode()
    if found not in READABLE_VERSIONS:
        raise StoreError(
            f"{path} has schema_version {found!r}, expected {SCHEMA_VERSION!r} (or "
            f"{', '.join(repr(v) for v in READABLE_VERSIONS[1:])}, read with the fields it "
            "has): regenerate it with this version of the package, python -m "
            "datasets.generate with the config stored beside it (<name>.yaml)")
    return found


def schema1_fields(n: int) -> dict:
    """What a schema-1.1 file lacks, as it is read: ``contributions_coherence`` is its
    ``contributions`` (the coherence label, its only one), ``interaction`` NaN (never
    computed), ``unit`` -1 (every record on the nominal gearbox), no references."""
    return {"interaction": np.full(n, np.nan, np.float32), "unit": np.full(n, -1, np.int32)}
