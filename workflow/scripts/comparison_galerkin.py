from rombench.io.provenance import start_job
from rombench.stages.galerkin import galerkin_fold_stage

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
galerkin_fold_stage(
    sm.params.scene,
    sm.input[0],
    sm.wildcards.split,
    int(sm.wildcards.fold),
    sm.output.errors,
    sm.output.costs,
)
