"""The rig classifier (:mod:`~models.rig.classifier`): windows of a vibration recording
of a bearing whose inner race turns, classified as healthy or by the faulty part, trained
on the simulated test rig (``sim.rig``) and read by ``python -m models.predict``."""
