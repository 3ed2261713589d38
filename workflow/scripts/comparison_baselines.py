from rombench.io.provenance import start_job
from rombench.stages.comparison import baselines_stage

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
baselines_stage(
    sm.params.scene,
    sm.input[0],
    sm.wildcards.split,
    sm.output.errors,
    sm.output.costs,
    sm.output.selection,
)
