"""The learned diagnoser: the 1D-CNN and what trains, stores and calibrates it.

- :mod:`~models.learned.cnn1d`: the network (WDCNN-style, multi-task);
- :mod:`~models.learned.training`: its training loop (shared by ``train.py`` and
  :class:`~models.learned.cnn_diagnoser.CNNDiagnoser`); :mod:`~models.learned.schedules`:
  a config's optimizer and learning-rate schedule;
- :mod:`~models.learned.checkpoint`: checkpoints, written atomically;
- :mod:`~models.learned.cnn_diagnoser`: the network with the fit / predict face of
  :mod:`models.base`; :mod:`~models.learned.cnn_ensemble`: several, averaged;
- :mod:`~models.learned.calibration`: calibration of the presence probabilities;
- :mod:`~models.learned.joint`: the compound set decided jointly from the six scores;
- :mod:`~models.learned.adaptation`: its scores carried to a new condition by healthy runs;
- :mod:`~models.learned.metrics_file`: a training run's ``metrics.csv``;
  :mod:`~models.learned.data_settings`: a training config's ``data.*``, read and checked.

Every module here but ``adaptation``, ``calibration``, ``data_settings``, ``joint`` and
``metrics_file`` imports torch; the
public names are listed by :mod:`models` (imported lazily).
"""
