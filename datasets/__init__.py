"""Labelled datasets of the simulator's records: generation, the HDF5 store, reading back.

Public face (imported lazily, so that ``import datasets.features`` stays light and
torch is imported only by :class:`IASDataset`):

- generating: :func:`load_config` (a composed Hydra config to a validated one),
  :func:`generate`;
- reading: :func:`check_dataset_file` (a file checked before any work),
  :func:`load_arrays` (plain arrays of chosen rows), :func:`split_records`,
  :class:`IASDataset` (the torch Dataset), :class:`Preprocessor` (a measured record to
  a network's input), :func:`add_noise`;
- references at each operating condition: :class:`HealthyReference`, :class:`NoiseFloor`.
"""

from importlib import import_module

_PUBLIC = {
    "load_config": "schema", "generate": "generate", "load_arrays": "store",
    "split_records": "splits", "IASDataset": "torch_dataset", "Preprocessor": "preprocess",
    "add_noise": "features", "HealthyReference": "healthy_reference",
    "NoiseFloor": "noise_floor", "check_dataset_file": "file_check",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str):
    if name in _PUBLIC:
        return getattr(import_module(f".{_PUBLIC[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
