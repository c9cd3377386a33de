"""McNemar's exact test against hand-computed cases."""

import math

import numpy as np
import pytest

from models.metrics import mcnemar_exact


def test_mcnemar_exact_is_the_binomial_tail_of_the_discordant_records():
    # 1 record only a gets right, 9 only b: p = 2 P(X <= 1), X ~ B(10, 1/2) = 2 * 11 / 1024.
    a = np.array([1] * 1 + [0] * 9 + [1] * 30 + [0] * 5, bool)
    b = np.array([0] * 1 + [1] * 9 + [1] * 30 + [0] * 5, bool)
    out = mcnemar_exact(a, b)
    assert (out["a_only"], out["b_only"]) == (1, 9)
    assert out["p_value"] == pytest.approx(2 * 11 / 1024, rel=1e-12)
    # balanced discordance: p = 1; none at all: p = 1
    assert mcnemar_exact([1, 0], [0, 1])["p_value"] == pytest.approx(1.0)
    assert mcnemar_exact([1, 1, 0], [1, 1, 0]) == {"a_only": 0, "b_only": 0, "p_value": 1.0}
    # 0 of 12: p = 2 / 2^12
    assert mcnemar_exact([0] * 12, [1] * 12)["p_value"] == pytest.approx(2 / 4096, rel=1e-12)
    assert math.isclose(mcnemar_exact([1] * 12, [0] * 12)["p_value"], 2 / 4096)
    with pytest.raises(ValueError, match="accepted two"):
        mcnemar_exact([1, 0], [1, 0, 1])
