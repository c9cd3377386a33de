"""The classical diagnosers and the line test: signal processing, no torch.

- :mod:`~models.classical.coherence`: the seed paper's coherence method;
- :mod:`~models.classical.envelope`: the envelope baseline (line levels of the
  fault families, a logistic regression);
- :mod:`~models.classical.trees`: gradient-boosted trees on the families' line levels;
- :mod:`~models.classical.row_store`: each record's readings kept on disk, so that a
  benchmark's splits over the same records compute each once;
- :mod:`~models.classical.line_test`: the line test of one recording's envelope
  spectrum (what ``python -m models.diagnose`` reports).
"""
