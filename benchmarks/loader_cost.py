"""Where a training's time goes, and what the loader's two savings are worth, side by side.

Run ``python benchmarks/loader_cost.py [--records 128] [--repeats 5] [overrides ...]``
(train.py's overrides; default ``experiment=benchmark_schema2_1 data.split.fold=0``,
which needs ``data/benchmark_schema2_1.h5`` and its measurement cache, made by
``benchmarks/diagnosis.py --measured``).

On one core, for the first ``--records`` items of the split's validation and training
loaders as ``train.py`` builds them, each timed ``--repeats`` times in turns (medians
printed, with their ratios):

- **a validation pass**: read afresh (every item prepared again, as before the replay)
  against replayed (:class:`models.learned.training.Replayed`, after its first pass);
- **a record's first read**: its measured IAS made by the unit's encoder (what a
  training's first epoch did) against read from the file's measurement cache
  (:mod:`datasets.measured_store`; the cache's one-off load into memory printed apart);
- **a training step**: preparing a batch of training items against the network's forward
  and backward pass over it (AdamW), the share of an epoch each takes.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.support.one_thread import pin_to_first_core  # noqa: E402

# isort: split
import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402


def _median_seconds(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--records", type=int, default=128)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("overrides", nargs="*",
                        default=["experiment=benchmark_schema2_1", "data.split.fold=0"])
    args = parser.parse_args(argv)
    if args.records < 1 or args.repeats < 1:
        parser.error("--records and --repeats: accepted integers >= 1")
    pin_to_first_core()

    import torch
    from hydra import compose, initialize_config_dir

    import train
    from datasets import measured_store
    from models.learned.training import EXTRA_INPUTS, Replayed, diagnosis_loss

    torch.set_num_threads(1)
    with initialize_config_dir(config_dir=str(ROOT / "configs"), version_base=None):
        cfg = compose("train", overrides=args.overrides)
    data = train.build_data(cfg)
    n = min(args.records, len(data["val"]), len(data["train"]))
    val = torch.utils.data.Subset(data["val"], range(n))
    batch = int(cfg.data.batch_size)

    def loader(dataset):
        return torch.utils.data.DataLoader(dataset, batch_size=batch)

    def fresh_pass():
        for _ in loader(val):
            pass

    replayed = Replayed(loader(val))
    list(replayed)  # its first pass reads the records

    def replayed_pass():
        for _ in replayed:
            pass

    fresh, replay = (_median_seconds(fresh_pass, args.repeats),
                     _median_seconds(replayed_pass, args.repeats))

    ds = data["train"]
    records = [int(r) for r in ds.records[:n]]
    encoder_path = ds._encoders[0]
    measured_store.forget()  # build_data's loaders may have read it already
    start = time.perf_counter()
    stored = measured_store.cached_measured(ds.paths[0], encoder_path, "signals")
    load_seconds = time.perf_counter() - start
    if stored is None:
        print("loader_cost: the file has no current measurement cache: run "
              "benchmarks/diagnosis.py --measured on it first", file=sys.stderr)
        return 1

    def by_encoder():
        for r in records:
            encoder_path.measure(ds.read_record(r), ds.fs, ds.table.unit[r],
                                 ds.table.nominal_speed[r], ds.table.encoder_seed[r])

    def from_store():
        for r in records:
            ds._encoded(r, ds.read_record(r), ds.table.encoder_seed)

    encoded, read = (_median_seconds(by_encoder, args.repeats),
                     _median_seconds(from_store, args.repeats))

    ds.set_epoch(1)
    items = torch.utils.data.Subset(ds, range(n))
    prepare = _median_seconds(lambda: list(loader(items)), args.repeats)
    model, _ = train.build_model(cfg, data["length"])
    optimizer = torch.optim.AdamW(model.parameters())
    batches = list(loader(items))
    model.train()

    def steps():
        for b in batches:
            extras = {k: b[k] for k in EXTRA_INPUTS if k in b}
            p, c = model(b["signal"], **extras)
            loss = diagnosis_loss(p, c, b["kinds"], b["contributions"], 1.0)[0]
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()

    network = _median_seconds(steps, args.repeats)

    ms = 1e3 / n
    print(f"{n} items, {args.repeats} repeats, medians on one core [ms per item]")
    print(f"validation pass:   afresh {fresh * ms:8.2f}   replayed {replay * ms:8.4f}   "
          f"(a replayed pass serves batches kept in memory)")
    print(f"first read:        encoder {encoded * ms:7.2f}   cache {read * ms:11.3f}   "
          f"ratio {encoded / read:8.0f}   (the cache's one-off load: {load_seconds:.1f} s)")
    print(f"training step:     preparing {prepare * ms:5.2f}   network {network * ms:9.2f}   "
          f"preparing's share {prepare / (prepare + network):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
