# Two commands do all the set-up on a fresh machine: `make demo` and `make test`.
# `make help` lists every target. Recipes are named, not spelled out: a training recipe is
# one configs/experiment/*.yaml overlay (experiment=...), a dataset one configs/dataset/*.yaml.
PYTHON ?= python3
VENV ?= .venv
TEST_WORKERS ?= 2
BIN := $(VENV)/bin
# The CPU build of torch on this project's machines; override for CUDA, e.g.
# make test TORCH_SPEC="torch==2.13.0 --index-url https://download.pytorch.org/whl/cu126"
TORCH_SPEC ?= torch==2.13.0
STAMP := $(VENV)/.installed
# The schema-1 benchmark's reading of the CNN: each whole record at once, thresholds re-tuned
# on the run's validation split read that way at 0 dB (docs/benchmark/archive); contributions
# scored against the seed paper's coherence share, the label of schema 1's figures.
CNN_READING := --cnn-whole --cnn-tune-snr 0 --contribution-label coherence
QUIET := executor.progress=false
QUIET_TRAIN := trainer.progress=false

.DEFAULT_GOAL := help
.PHONY: help env demo demo-sim test test-slow lint bench bench-projection bench-diagnosis \
	bench-schema2-1 \
	archive-bench-schema1 archive-bench-20k archive-bench-long archive-bench-long-10k \
	archive-bench-without-same-part clean clean-numba

help:  ## this list
	@awk 'BEGIN {FS = ":.*## "} /^[a-zA-Z0-9_-]+:.*## / {printf "  %-34s %s\n", $$1, $$2}' \
		$(MAKEFILE_LIST)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q $(TORCH_SPEC)
	$(BIN)/pip install -q -e '.[dev,dask]'
	touch $(STAMP)

env: $(STAMP)  ## create .venv/ and install the project (torch first, TORCH_SPEC)

# The demo's dataset is its own: remade (dataset.overwrite) when the demo's config changes.
demo: env  ## the whole job, small: 240 records, the CNN, the benchmark (~6 min)
	$(BIN)/python -m datasets.generate dataset=demo $(QUIET) hydra.run.dir=outputs/demo/generate
	$(BIN)/python train.py experiment=demo
	$(BIN)/python train.py experiment=demo_operating
	$(BIN)/python benchmarks/diagnosis.py --data data/demo.h5 --out outputs/demo/benchmark \
		--cnn-checkpoint outputs/demo/train/checkpoints/best.pt \
		--cnn-operating-checkpoint outputs/demo/train_operating/checkpoints/best.pt --cnn-whole \
		--contribution-label coherence

demo-sim: env  ## simulate one compound fault: IAS record + figure (outputs/demo/sim)
	$(BIN)/python -m sim 'faults=[localized_outer,distributed_inner]' signal.duration=4 \
		hydra.run.dir=outputs/demo/sim

test: env  ## the default test suite (what CI runs), on TEST_WORKERS processes (pytest-xdist)
	$(BIN)/pytest -q -n $(TEST_WORKERS)

test-slow: env  ## the long checks only
	$(BIN)/pytest -q -n $(TEST_WORKERS) -m slow

lint: env  ## ruff
	$(BIN)/ruff check .

bench: env  ## speed benchmarks: simulation, batched integration, generation (docs/SPEED.md)
	$(BIN)/python benchmarks/sim_speed.py
	$(BIN)/python benchmarks/batch_speed.py
	$(BIN)/python benchmarks/generate_speed.py

bench-projection: env  ## 10,000 records' time from 1,000, batched and single-record (~40 min, 2 cores)
	$(BIN)/python benchmarks/generation_projection.py --records 1000 --batch 8 0

# The benchmark of record (docs/benchmark/README.md): schema-2 records as the encoder
# measures them, noise at each unit's healthy floor, split by unit; the CNN of two seeds and
# split by operating condition, against the coherence, envelope and tree baselines.
S2 := outputs/benchmark_schema2
S2_READING := --data data/benchmark_schema2.h5 --split-by unit --measured --noise-on reference \
	--coherence-orders dataset --threshold accuracy --cnn-whole --cnn-tune-snr matched
S2_METHODS := --methods cnn coherence envelope trees

bench-diagnosis: env  ## the benchmark of record: 10,000 schema-2 records, CNN x 2 seeds vs 3 baselines (~7 h, 2 cores)
	$(BIN)/python -m datasets.generate dataset=benchmark_schema2 $(QUIET) \
		hydra.run.dir=$(S2)/generate
	$(BIN)/python train.py experiment=benchmark_schema2 $(QUIET_TRAIN)
	$(BIN)/python train.py experiment=benchmark_schema2 seed=1 $(QUIET_TRAIN) \
		hydra.run.dir=$(S2)/train_seed1
	$(BIN)/python train.py experiment=benchmark_schema2_operating $(QUIET_TRAIN)
	$(BIN)/python train.py experiment=benchmark_schema2_operating seed=1 $(QUIET_TRAIN) \
		hydra.run.dir=$(S2)/train_operating_seed1
	$(BIN)/python benchmarks/diagnosis.py $(S2_READING) $(S2_METHODS) --out $(S2)/diagnosis \
		--cnn-checkpoint $(S2)/train/checkpoints/best.pt \
		--cnn-operating-checkpoint $(S2)/train_operating/checkpoints/best.pt
	$(BIN)/python benchmarks/diagnosis.py $(S2_READING) $(S2_METHODS) --out $(S2)/diagnosis_seed1 \
		--seed 1 --cnn-checkpoint $(S2)/train_seed1/checkpoints/best.pt --no-operating-split
	$(BIN)/python benchmarks/diagnosis.py $(S2_READING) --out $(S2)/diagnosis_seed1_operating \
		--seed 1 --methods cnn --operating-split-only \
		--cnn-operating-checkpoint $(S2)/train_operating_seed1/checkpoints/best.pt
	$(BIN)/python benchmarks/merge_results.py --out $(S2)/seed1 \
		$(S2)/diagnosis_seed1/results.json $(S2)/diagnosis_seed1_operating/results.json
	$(BIN)/python benchmarks/seed_spread.py --out $(S2)/seeds \
		$(S2)/diagnosis/results.json $(S2)/seed1/results.json

# The schema-2.1 benchmark (docs/benchmark/DEFINITION_2_1.md, issue 38): the SNR on the
# healthy gearbox's vibration, 5 folds of disjoint test units and the split by operating
# condition, schema 2.0's CNN recipe against the baselines at their strongest, the encoder
# axis on fold 0. It becomes bench-diagnosis once its run is published.
LANES ?= 1

bench-schema2-1: env  ## the schema-2.1 benchmark: 10,000 records of 3.2 s, 5 folds and the operating split (resumable; LANES=2 on 2 cores)
	$(BIN)/python benchmarks/schema2_1_run.py --lanes $(LANES)

archive-bench-schema1: env  ## archived: the schema-1 benchmark of record, 10,000 records (~3.5 h)
	$(BIN)/python -m datasets.generate dataset=benchmark $(QUIET) \
		hydra.run.dir=outputs/benchmark/generate
	$(BIN)/python train.py experiment=benchmark $(QUIET_TRAIN)
	$(BIN)/python train.py experiment=benchmark_operating $(QUIET_TRAIN)
	$(BIN)/python benchmarks/diagnosis.py --data data/benchmark.h5 --out outputs/benchmark/diagnosis \
		--cnn-checkpoint outputs/benchmark/train/checkpoints/best.pt \
		--cnn-operating-checkpoint outputs/benchmark/train_operating/checkpoints/best.pt \
		$(CNN_READING)

# Archived recipes: the schema-1 experiments of docs/benchmark/NOTEBOOK.md, kept so that
# their numbers can be reproduced (docs/benchmark/README.md lists what each answered).

archive-bench-20k: env  ## archived: the earlier wdcnn_welch recipe on 20,000 records (~3 h)
	$(BIN)/python -m datasets.generate dataset=archive/benchmark_20k $(QUIET) \
		$(if $(wildcard data/benchmark.h5),'dataset.reuse=[data/benchmark.h5]') \
		hydra.run.dir=outputs/benchmark/generate_20k
	$(BIN)/python train.py experiment=archive/benchmark_20k $(QUIET_TRAIN)
	$(BIN)/python benchmarks/diagnosis.py --data data/benchmark_20k.h5 \
		--out outputs/benchmark/diagnosis_20k --cnn-checkpoint outputs/benchmark/train_20k/checkpoints/best.pt \
		$(CNN_READING) --no-operating-split

archive-bench-long: env  ## archived: 5,000 records of 3.2 s, CNN and coherence (~2 h)
	$(BIN)/python -m datasets.generate dataset=archive/benchmark_long $(QUIET) \
		hydra.run.dir=outputs/benchmark/generate_long
	$(BIN)/python train.py experiment=archive/benchmark_long $(QUIET_TRAIN)
	$(BIN)/python benchmarks/diagnosis.py --data data/benchmark_long.h5 \
		--out outputs/benchmark/diagnosis_long --cnn-checkpoint outputs/benchmark/train_long/checkpoints/best.pt \
		$(CNN_READING) --methods cnn coherence --no-operating-split

archive-bench-long-10k: env  ## archived: the record's benchmark on records of 3.2 s (~6 h)
	$(BIN)/python -m datasets.generate dataset=archive/benchmark_long_10k $(QUIET) \
		$(if $(wildcard data/benchmark_long.h5),'dataset.reuse=[data/benchmark_long.h5]') \
		hydra.run.dir=outputs/benchmark/generate_long_10k
	$(BIN)/python train.py experiment=archive/benchmark_long_10k $(QUIET_TRAIN)
	$(BIN)/python train.py experiment=archive/benchmark_long_10k_operating $(QUIET_TRAIN)
	$(BIN)/python benchmarks/diagnosis.py --data data/benchmark_long_10k.h5 \
		--out outputs/benchmark/diagnosis_long_10k \
		--cnn-checkpoint outputs/benchmark/train_long_10k/checkpoints/best.pt \
		--cnn-operating-checkpoint outputs/benchmark/train_long_10k_operating/checkpoints/best.pt \
		$(CNN_READING)

archive-bench-without-same-part: env  ## archived: no same-part compounds, noise at a sensor's floor (~1 h)
	$(BIN)/python -m datasets.generate dataset=benchmark $(QUIET) \
		hydra.run.dir=outputs/benchmark/generate
	test -f data/benchmark_without_same_part.h5 || $(BIN)/python experiments/without_same_part.py \
		--data data/benchmark.h5 --out data/benchmark_without_same_part.h5
	$(BIN)/python train.py experiment=archive/without_same_part $(QUIET_TRAIN)
	$(BIN)/python benchmarks/diagnosis.py --data data/benchmark_without_same_part.h5 \
		--out outputs/benchmark/diagnosis_without_same_part \
		--cnn-checkpoint outputs/benchmark/train_without_same_part/checkpoints/best.pt \
		$(CNN_READING) --noise-on healthy --no-operating-split

clean:  ## remove .venv/, outputs/ and caches (data/ stays)
	rm -rf $(VENV) outputs .pytest_cache
	$(MAKE) clean-numba

# numba's cache notices a change of a kernel's own file, not of a function it calls from
# another file (sim/rhs.py's, inlined into sim/integrate.py's rk4): after such an edit,
# clear it, or a kernel keeps the old code (CONTRIBUTING.md).
clean-numba:  ## remove numba's compiled kernels (after editing a kernel another file calls)
	find sim benchmarks datasets models -name '*.nbi' -delete -o -name '*.nbc' -delete
