"""Where does a real encoder sit on the schema-2.1 benchmark's noise axis?

Run ``python experiments/encoder_noise_level.py [--duration S]``.

The schema-2.1 benchmark sets its SNR on the healthy gearbox's vibration: the power of a
record's true healthy reference above 4 times the speed loop's bandwidth (20 Hz;
:func:`datasets.features.vibration_power`, docs/benchmark/DEFINITION_2_1.md). An encoder
adds noise of its own (line errors, the counter's quantisation, timing jitter). This
measures it on the same axis: healthy records of a unit at the ``iso_standard`` grade
(``configs/gearbox/unit_iso.yaml``) with schema 2.1's effects, at the corners of the
benchmark's conditions (600 and 1200 rpm, 100 and 500 N m), each measured by encoders
one factor at a time from ``Encoder.typical()`` (2048 lines, 50 MHz, 5 ns, its line
errors): the encoder's noise is the measured IAS less the true one, and its SNR is
``10 log10(P_vibration / P_encoder)``, both powers above the cut. Printed: a table of
the encoder's equivalent SNR [dB] per encoder and condition; the median over conditions
is the point the benchmark's figure draws beside its SNR grid.

Result (2026-12-24, 1.6 s records): the typical encoder sits at -23.6 dB (median; -20.0
to -26.2 over the four conditions), below the grid's -20 dB. Its line errors dominate
(without them +3.1 dB; ten times them -43.2 dB): a unit's line errors repeat every
revolution, so they are a pattern at every carrier order up to the line count, the same
in the unit's reference, not white noise. The counter's clock changes nothing (10-100
MHz within 0.2 dB); jitter counts from 500 ns (-33.7 dB); fewer lines, less noise (256:
-8.5 dB, 1024: -20.1 dB), a line error of a fixed angle being a smaller share of a coarser
line's interval.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.support.encoder_noise import equivalent_snr_db  # noqa: E402

ENCODERS = {"typical (2048 lines, 50 MHz, 5 ns)": {},
            "256 lines": {"lines": 256}, "1024 lines": {"lines": 1024},
            "8192 lines": {"lines": 8192},
            "10 MHz": {"clock_hz": 10e6}, "100 MHz": {"clock_hz": 100e6},
            "50 ns jitter": {"jitter_rms": 50e-9}, "500 ns jitter": {"jitter_rms": 500e-9},
            "no line errors": {"line_error_rms_deg": 0.0},
            "10x line errors": {"line_error_rms_deg": 1.4e-3}}
"""Each encoder measured: its changes to ``Encoder.typical()``."""
CONDITIONS = [(600.0, 100.0), (600.0, 500.0), (1200.0, 100.0), (1200.0, 500.0)]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.6, help="record length [s]")
    args = parser.parse_args(argv)
    if not args.duration > 0:
        parser.error("--duration: > 0 s")

    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    import sim
    from datasets.noise_floor import NOISE_CUT_FACTOR
    from sim.encoder import Encoder, measure

    with initialize_config_dir(config_dir=str(ROOT / "configs"), version_base="1.3"):
        fx = OmegaConf.to_container(compose(config_name="sim", overrides=[
            "effects=realistic"]).effects)
        gb = OmegaConf.to_container(compose(config_name="sim", overrides=[
            "gearbox=unit_iso"]).gearbox)
    gearbox = sim.Gearbox(**gb)
    cut = NOISE_CUT_FACTOR * gearbox.speed_control_bandwidth
    signal = sim.Signal(fs=5120.0, duration=args.duration, settle_time=0.5)
    rows = {name: [] for name in ENCODERS}
    for k, (rpm, torque) in enumerate(CONDITIONS):
        case = sim.Case(signal=signal, gearbox=gearbox,
                        operating=sim.Operating(rpm, torque))
        record = sim.simulate(replace(case, effects=sim.Effects(**{**fx, "seed": 2 * k + 1})))
        reference = sim.simulate(replace(case, effects=sim.Effects(**{**fx,
                                                                      "seed": 2 * k + 2})))
        for name, changes in ENCODERS.items():
            encoder = Encoder.typical(**changes)
            rng = np.random.default_rng(k)
            measured = measure(record.carrier_ias, signal.fs, encoder, rng=rng).ias
            rows[name].append(equivalent_snr_db(record.carrier_ias, measured,
                                                reference.carrier_ias, signal.fs, cut))
    print(f"the encoder's noise as an SNR on the vibration axis (above {cut:g} Hz), "
          f"healthy records of {args.duration:g} s, gearbox=unit_iso, effects=realistic\n")
    header = " | ".join(f"{rpm:g} rpm, {t:g} N m" for rpm, t in CONDITIONS)
    print(f"| encoder | {header} | median |")
    print("|---|" + "---:|" * (len(CONDITIONS) + 1))
    for name, values in rows.items():
        cells = " | ".join(f"{v:.1f}" for v in values)
        print(f"| {name} | {cells} | {np.median(values):.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
