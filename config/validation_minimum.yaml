# An overlay, not a study: torn_spheroid's converged networks (the comparison's) trained to
# their validation minimum. Give it after the study's config; Snakemake merges the files in
# order:
#   snakemake --configfile config/config.yaml config/validation_minimum.yaml
# The learning rate decays from 1e-3 to 1e-5 over the first 8000 epochs, as in the committed
# study, then holds at 1e-5 until patience (400 epochs without a new least validation loss)
# ends the training, or the cap does. A network that stopped before 8000 epochs trains bit
# for bit as in the committed study. Measured on kfold folds 0 to 3 (docs/results.md, "Why
# the networks fall short"): POD-ML stops by patience at 118380 epochs on fold 0, ML after
# 21174 and 36536 epochs on folds 0 and 2 and was still improving at 40000 on folds 1 and
# 3; at 0.037 s of CPU per ML epoch a kfold fold of ML costs up to 2 h of CPU at this cap:
# cluster or GPU work (config/gpu.yaml combines with it).
scenes:
  torn_spheroid:
    ml:
      converged:
        epochs: 200000
        decay_epochs: 8000
