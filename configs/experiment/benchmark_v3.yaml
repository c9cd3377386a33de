# @package _global_
# The network's recipe of record (issue 39), chosen on fold 0's validation units by the
# rule of docs/TRAINING.md ("Choosing the recipe of record"; figure: held-out exact match
# averaged over the six SNRs of the noise axis of record):
#   the reference recipe (experiment=benchmark_schema2_1, 0.624), trained also on the
#   10,000 records of other gearboxes of data/benchmark_schema2_1_more.h5
#   (dataset=benchmark_schema2_1 dataset.seed=2027): 0.652, adopted (seed gap 0.012).
#   Not adopted (each within or below the gap): the reference in every branch (0.607),
#   training to a plateau (0.622), the checkpoint chosen across the SNRs (0.620), the
#   residual against 3 healthy runs averaged (0.619), stronger dropout (0.626), stronger
#   weight decay (0.619), joint decisions (0.566), the two-network ensemble (0.628).
# A fold trains on about 17,000 records (fold 0: its own 6,924 and the 10,000).
# One run a fold:
#   python train.py experiment=benchmark_v3 data.split.fold=K   # K = 0..4
defaults:
  - benchmark_schema2_1

data:
  extra_train_paths: [data/benchmark_schema2_1_more.h5]

hydra:
  run:
    dir: outputs/benchmark_v3/train_fold${data.split.fold}
