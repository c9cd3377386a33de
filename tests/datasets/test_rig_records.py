"""datasets.rig_records: reproducible, per-record seeded rig records (docs/RIG_CLASSIFIER.md)."""

import numpy as np
import pytest

from datasets import rig_records as rr


def test_same_seed_same_record_other_index_other_record():
    a = rr.generate_record("cwru_6205_de", "outer", 5, 3, duration=0.2)
    b = rr.generate_record("cwru_6205_de", "outer", 5, 3, duration=0.2)
    c = rr.generate_record("cwru_6205_de", "outer", 5, 4, duration=0.2)
    np.testing.assert_array_equal(a.signal, b.signal)
    assert a.shaft_hz == b.shaft_hz and a.case == b.case
    assert a.case != c.case and not np.allclose(a.signal, c.signal)
    # a record does not depend on what was drawn before it
    batch = rr.generate(1, 5, rigs=("cwru_6205_de",), duration=0.2, first_index=3)
    np.testing.assert_array_equal(batch[rr.CLASSES.index("outer")].signal, a.signal)


def test_randomised_draw_stays_in_its_ranges_and_nominal_does_not_vary():
    for i in range(6):
        case = rr.draw_case("mfpt", "inner", rr.record_rng(1, "mfpt", "inner", i))
        low, high = rr.SPEED_RANGE_RPM["mfpt"]
        assert low <= case.shaft_speed_rpm <= high
        lo, hi = rr.LOAD_RANGE_N["mfpt"]
        assert lo <= case.radial_load <= hi
        assert 0 < case.slip_rms < 0.1 and case.faults[0].kind == "localized_inner"
        assert all(r.frequency < case.fs / 2 for r in case.resonances)
    nominal = [rr.draw_case("cwru_6205_de", "ball", rr.record_rng(1, "cwru_6205_de", "ball", i),
                            realism=False, index=i) for i in range(2)]
    assert all(c.slip_rms == 0 for c in nominal)
    assert nominal[0].resonances == nominal[1].resonances
    assert nominal[0].faults[0].position_deg == 0


def test_windows_and_refusals():
    w = rr.cut_windows(np.arange(10.0), 2.0, 1.5)  # 3 samples a window
    np.testing.assert_array_equal(w, [[0, 1, 2], [3, 4, 5], [6, 7, 8]])
    with pytest.raises(ValueError, match="rig"):
        rr.record_rng(0, "nope", "healthy", 0)
    with pytest.raises(ValueError, match="label"):
        rr.record_rng(0, "mfpt", "cage", 0)
