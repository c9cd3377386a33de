"""Several trained CNNs read as one diagnoser: their outputs averaged per record.

Members are averaged the way one network's windows of a record are
(:func:`models.learned.training.by_record`): the mean of their presence scores
against the thresholds, and the softmax, over the kinds judged present, of
the mean of their contribution logits. An ensemble of one is its member.
Members should come from runs on the same split (the benchmark checks it).
"""

from __future__ import annotations

import numpy as np

from ..base import Diagnosis, Records, check_criterion, check_labels
from .cnn_diagnoser import CNNDiagnoser
from .training import diagnosis_of, tuned_thresholds


class CNNEnsemble:
    """Fitted :class:`CNNDiagnoser` members, predicting together.

    Parameters
    ----------
    members : sequence of CNNDiagnoser
        Fitted, each set to read records as it should (``whole``, windows).

    Attributes
    ----------
    thresholds_ : ndarray
        (6,) presence thresholds on the mean score: the members' mean until
        :meth:`tune_thresholds` tunes them on the ensemble's own scores.
    joint_ : models.learned.joint.JointDecision or None
        Set, the compound set is decided jointly from the six scores instead of by the
        thresholds (``benchmarks/diagnosis.py --cnn-joint``).
    """

    joint_ = None

    def __init__(self, members):
        self.members = list(members)
        if not self.members or not all(isinstance(m, CNNDiagnoser) and hasattr(m, "model_")
                                       for m in self.members):
            raise ValueError(f"members = {members!r}: accepted one or more fitted "
                             "CNNDiagnoser")
        runs = {int(m.reference_runs) for m in self.members}
        if len(runs) > 1:
            raise ValueError(f"members average {sorted(runs)} healthy runs a record: "
                             "accepted members that read records alike (one reference_runs)")
        self.reference_runs = runs.pop()
        """The healthy runs a record's reference averages, as each member reads it."""
        self.thresholds_ = np.mean([m.thresholds_ for m in self.members], axis=0)

    def record_outputs(self, records: Records) -> tuple[np.ndarray, np.ndarray]:
        """Per record: the members' mean presence scores and mean contribution logits."""
        outputs = [m.record_outputs(records) for m in self.members]
        return (np.mean([scores for scores, _ in outputs], axis=0),
                np.mean([logits for _, logits in outputs], axis=0))

    def predict(self, records: Records) -> Diagnosis:
        """The diagnosis of each record: scores, kinds present, contributions."""
        return diagnosis_of(*self.record_outputs(records), self.thresholds_,
                            self.joint_)

    def tune_thresholds(self, records: Records, labels: dict,
                        criterion: str = "f1") -> CNNEnsemble:
        """Per kind, the F1-best (or accuracy-best) threshold on the ensemble's scores of a
        validation split."""
        check_criterion(criterion)  # before every network reads the records
        kinds, _ = check_labels(records, labels)
        self.thresholds_ = tuned_thresholds(self.record_outputs(records)[0], kinds, criterion)
        return self
