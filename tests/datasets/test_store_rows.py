"""datasets.store.load_arrays(rows=...) reads the rows asked for and no others, in the
caller's order, repeats and all."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

import sim
from datasets import file_check
from datasets.file_check import DatasetFileError
from datasets.store import load_arrays
from tests.datasets.conftest import write_synthetic_dataset

N_RECORDS, N_SAMPLES = 8, 256
PER_RECORD = ("signals", "references", "kinds", "class_id", "contributions",
              "contributions_coherence", "interaction", "operating", "index", "unit")


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    """An 8-record file with references (each row's reference its signal reversed) and a
    real case (load_arrays builds a sim.Case of the first)."""
    path = write_synthetic_dataset(tmp_path_factory.mktemp("rows") / "d.h5",
                                   list(range(N_RECORDS)), 900.0, 60.0, n_samples=N_SAMPLES)
    case = json.dumps(sim.Case().to_dict(), sort_keys=True)
    with h5py.File(path, "r+") as f:
        del f["records/case"]
        f.create_dataset("records/case", data=[case] * N_RECORDS, dtype=h5py.string_dtype())
        f.create_dataset("references", data=f["signals"][:][:, ::-1], chunks=(1, N_SAMPLES),
                         compression="lzf")
    return path


@pytest.mark.parametrize("rows", [[3], [5, 1, 3], [2, 2, 0, 2], [6, 7, 0, 1, 2], []])
def test_the_rows_asked_for_are_the_full_reads_rows_in_the_callers_order(stored, rows):
    full = load_arrays(stored, references=True)
    got = load_arrays(stored, rows, references=True)
    for key in PER_RECORD:
        np.testing.assert_array_equal(got[key], full[key][rows], err_msg=key)
    assert got["fs"] == full["fs"] and got["base_case"] == full["base_case"]
    assert "references" not in load_arrays(stored, rows)


def test_only_the_rows_asked_for_are_read(stored, tmp_path, monkeypatch):
    bad = tmp_path / "bad.h5"
    bad.write_bytes(stored.read_bytes())
    with h5py.File(bad, "r+") as f:  # signals row 0, reference 4 overwritten; row 6 NaN
        chunks = [f[name].id.get_chunk_info(row)
                  for name, row in (("signals", 0), ("references", 4))]
        f["signals"][6, 10] = np.nan
    with open(bad, "r+b") as fh:
        for chunk in chunks:
            fh.seek(chunk.byte_offset)
            fh.write(b"\xff" * chunk.size)
    rows = [5, 1, 3, 3, 2, 7]
    got = load_arrays(bad, rows, references=True)  # never reads rows 0, 4 or 6
    full = load_arrays(stored, references=True)
    for key in ("signals", "references"):
        np.testing.assert_array_equal(got[key], full[key][rows])
    with pytest.raises(DatasetFileError, match=f"{bad}: signals row 0 "):
        load_arrays(bad)
    with pytest.raises(DatasetFileError, match="signals row 6 .*holds 1 NaN"):
        load_arrays(bad, [7, 6])
    with pytest.raises(DatasetFileError, match="references row 4 "):  # checked, not kept
        load_arrays(bad, [4])

    read = []  # (dataset, first row, rows) of every read of samples
    read_direct = h5py.Dataset.read_direct

    def counted(self, dest, source_sel=None, dest_sel=None):
        if self.name in ("/signals", "/references"):
            read.append((self.name, source_sel.start, source_sel.stop - source_sel.start))
        return read_direct(self, dest, source_sel, dest_sel)
    monkeypatch.setattr(h5py.Dataset, "read_direct", counted)
    load_arrays(stored, rows, references=True)
    # each distinct row once, consecutive rows as one slice: 1-3, 5, 7
    assert read == [(name, start, size) for name in ("/signals", "/references")
                    for start, size in ((1, 3), (5, 1), (7, 1))]
    read.clear()
    monkeypatch.setattr(file_check, "SCAN_BYTES", 2 * N_SAMPLES * 4)  # two rows a block
    load_arrays(stored, [0, 1, 2, 3, 4])
    assert [r for r in read if r[0] == "/signals"] == [("/signals", 0, 2), ("/signals", 2, 2),
                                                        ("/signals", 4, 1)]
