from rombench.io.provenance import start_job
from rombench.stages.grom import ml_fold_stage

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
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
