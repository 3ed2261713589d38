from rombench.io.provenance import start_job
from rombench.stages.prediction import fold_stage

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
fold_stage(
    sm.wildcards.scene,
    sm.params.scene,
    sm.input[0],
    sm.wildcards.split,
    int(sm.wildcards.fold),
    sm.output.h5,
)
