name: adamw
lr: 1.0e-3
weight_decay: 1.0e-4
betas: [0.9, 0.999]
momentum: null               # sgd only
scheduler: cosine            # cosine (over trainer.max_epochs) | plateau | none
# scheduler=plateau: the LR times plateau.factor (0.5) after plateau.patience (3) epochs
# without a better trainer.monitor, down to plateau.min_lr (1e-5); the run stops once at
# min_lr that many epochs have not improved it (trainer.max_epochs a cap, trainer.patience
# a backstop). Set with +optimizer.plateau={factor:0.5,patience:3,min_lr:1e-5}.
