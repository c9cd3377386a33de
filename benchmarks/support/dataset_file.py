"""What the benchmark reads from its data file beside the arrays: the waviness orders its
records draw, and its records as each unit's encoder measures them.

:func:`drawn_orders` reads a schema-2 file's stored ``dataset.severity.waviness_order``
(``--coherence-orders dataset``, ``--trees-orders dataset``);
:func:`measure_through_encoder` replaces the true IAS with the measured one
(``--measured``), cached beside the file. Used by ``benchmarks/diagnosis.py``.
"""

from __future__ import annotations


def measure_through_encoder(data: dict, path, cache: bool = True) -> str:
    """Replace the true IAS of ``data`` (every row of the file, in order) and of its
    references with what each record's unit's encoder measures
    (:class:`datasets.measurement.FileEncoder`: the file's encoder, the unit's line
    errors, the record's jitter seeds), as ``train.py data.measured=true`` serves them.

    With ``cache``, the measured records are kept in ``<file>.measured/<key>.npz``
    beside the data file (:func:`datasets.measurement.measure_file`; 16 bytes a sample of
    a file with references: 1.3 GB for the benchmark's 10,000 records), and a later run
    reads them there instead of measuring them again. The key hashes the file's bytes,
    the encoder's settings and the measuring code: a change to any of them misses it, and
    the records measured anew replace it. Returns where the records came from."""
    from datasets.measurement import measure_file

    return measure_file(data, path, cache=cache)


def drawn_orders(path) -> list[int] | None:
    """The waviness orders a schema-2 file's records draw (its stored
    ``dataset.severity.waviness_order``, both ends in); None for an older file, whose
    benchmark of record used the seed paper's one signature a kind, or one the generator
    did not make."""
    import h5py
    from omegaconf import OmegaConf

    from datasets.file_layout import SCHEMA2_VERSIONS

    with h5py.File(path, "r") as f:
        if f.attrs.get("schema_version") not in SCHEMA2_VERSIONS:
            return None
        config = OmegaConf.create(f.attrs["config"])
    drawn = OmegaConf.select(config, "dataset.severity.waviness_order")
    if drawn is None:  # a file not made by the generator (a synthetic one)
        return None
    low, high = drawn
    return list(range(int(low), int(high) + 1))
