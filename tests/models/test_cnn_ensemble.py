"""models.learned.cnn_ensemble: members averaged per record as one network's windows are."""

import numpy as np
import pytest

from models.learned.cnn_diagnoser import CNNDiagnoser
from models.learned.cnn_ensemble import CNNEnsemble
from tests.models.test_cnn import learnable

NET = {"first_kernel": 32, "first_stride": 8, "channels": (8, 16, 16, 16),
       "spectrum_bins": 64, "spectrum_channels": (4, 4), "spectrum_segment": 256,
       "spectrum_hop": 32}


@pytest.fixture(scope="module")
def two():
    records, labels, _ = learnable(30, seed=9)
    members = [CNNDiagnoser(length=320, whole=True, epochs=2, batch_size=5, device="cpu",
                            net=NET, seed=s, threshold=0.3 + 0.2 * s).fit(records, labels)
               for s in (0, 1)]
    return records, labels, members


def test_an_ensemble_of_one_is_its_member(two):
    records, _, (member, _) = two
    alone, ensemble = member.predict(records), CNNEnsemble([member]).predict(records)
    for field in ("kinds", "scores", "contributions"):
        np.testing.assert_array_equal(getattr(ensemble, field), getattr(alone, field))


def test_two_members_average_scores_and_contribution_logits(two):
    records, labels, members = two
    ensemble = CNNEnsemble(members)
    (s0, l0), (s1, l1) = (m.record_outputs(records) for m in members)
    np.testing.assert_allclose(ensemble.thresholds_, [0.4] * 6)  # the members' 0.3 and 0.5
    got = ensemble.predict(records)
    scores = (s0 + s1) / 2
    np.testing.assert_allclose(got.scores, scores, rtol=1e-12)
    np.testing.assert_array_equal(got.kinds, scores > 0.4)
    # The softmax of the mean logits over the kinds present (numpy, float64), 0 elsewhere.
    z = np.where(got.kinds, (l0 + l1) / 2, -np.inf)
    e = np.exp(z - np.where(got.kinds.any(1), z.max(1), 0)[:, None])
    shares = np.where(got.kinds.any(1)[:, None], e / np.maximum(e.sum(1), 1e-300)[:, None], 0)
    np.testing.assert_allclose(got.contributions, shares, atol=1e-6)
    assert np.any(got.kinds.sum(1) > 1)  # some records share a contribution
    tuned = ensemble.tune_thresholds(records, labels).thresholds_
    assert tuned.shape == (6,) and not np.allclose(tuned, 0.4)
    np.testing.assert_array_equal(ensemble.predict(records).kinds, scores > tuned)


def test_members_must_be_fitted_cnns():
    with pytest.raises(ValueError, match="members = \\[\\]: accepted one or more fitted "):
        CNNEnsemble([])
    for member in ("best.pt", CNNDiagnoser()):
        with pytest.raises(ValueError, match="accepted one or more fitted CNNDiagnoser"):
            CNNEnsemble([member])
