from rombench.stages.grom import ml_fold_stage
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
w = sm.wildcards
ml_fold_stage(
    sm.params.scene,
    sm.input[0],
    int(w.width),
    int(w.depth),
    int(w.fold),
    sm.output[0],
    threads=sm.threads,
    split=getattr(w, "split", "kfold"),
    recipe=getattr(w, "recipe", "paper"),
)
