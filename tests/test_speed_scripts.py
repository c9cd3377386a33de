"""The batched-integration speed scripts run end to end on a couple of short records
(slow: each compiles the batched kernel and runs real records)."""

import re

import pytest

from tests.conftest import load_benchmark


@pytest.mark.slow
def test_batch_speed_checks_bit_for_bit_and_prints_its_ratio(capsys):
    assert load_benchmark("batch_speed").main(
        ["--records", "2", "--duration", "0.2", "--repeats", "1", "--chunks", "2"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"\| batched, 2 records a task \| [\d.]+ \| [\d.]+ \| [\d.]+ \| \d+ MiB \|",
                     out)
    assert "x the single-record kernel's records per CPU second" in out


@pytest.mark.slow
def test_generation_projection_measures_both_sides(capsys):
    assert load_benchmark("generation_projection").main(
        ["--records", "2", "--batch", "2", "0", "--workers", "1"]) == 0
    out = capsys.readouterr().out
    rows = re.findall(r"^\| (single-record kernel|batched, 2 records a task) \| 2 \| \d+ \|",
                      out, flags=re.M)
    assert sorted(rows) == ["batched, 2 records a task", "single-record kernel"]
    assert "10,000 records, projected" in out and "MiB" in out
