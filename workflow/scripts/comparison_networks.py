from rombench.io.provenance import start_job
from rombench.stages.comparison import networks_stage

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
networks_stage(
    sm.params.scene,
    sm.input.snapshots,
    list(sm.input.folds),
    sm.output.errors,
    sm.output.costs,
    sm.output.selection,
)
