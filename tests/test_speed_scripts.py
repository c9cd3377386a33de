"""The speed scripts run end to end on a couple of short records (the batched ones slow:
each compiles the batched kernel and runs real records)."""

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


def test_the_frozen_kernel_of_76bd0b2_makes_todays_records_and_is_timed_beside_it():
    """benchmarks/support/frozen_kernel.py is the kernel before schema 2: on the ideal gearbox and
    the compound fault it gives today's records bit for bit (``against_frozen`` refuses
    to time kernels that differ), and every row is a ratio to its ideal gearbox."""
    import numpy as np

    import sim
    from benchmarks.support import frozen_kernel
    from sim.integrate import prepare, rk4

    speed = load_benchmark("sim_speed")
    run = prepare(sim.Case(signal=sim.Signal(duration=0.02, settle_time=0.0),
                           faults=speed.COMPOUND))
    today = rk4(run.q0.copy(), np.zeros_like(run.q0), 0.0, run.dt, run.n_steps,
                *run.recorders, run.args)
    old = frozen_kernel.rk4(run.q0.copy(), np.zeros_like(run.q0), 0.0, run.dt, run.n_steps,
                            *run.recorders, frozen_kernel.frozen_args(run.args))
    np.testing.assert_array_equal(today[0], old[0])
    rows = speed.against_frozen(duration=0.02, repeats=1)
    names = [name for name, _, _ in rows]
    assert names == ["76bd0b2, ideal", "76bd0b2, compound", "ideal", "compound",
                     "every effect on", "every effect on, compound"]
    assert rows[0][2] == 1.0 and all(seconds > 0 and ratio > 0 for _, seconds, ratio in rows)
