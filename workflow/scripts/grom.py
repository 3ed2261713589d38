from rombench.io.provenance import start_job
from rombench.stages.grom import grom_stage

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
grom_stage(
    sm.params.scene,
    sm.input.snapshots,
    sm.input.basis,
    sm.output.errors,
    sm.output.metrics,
    sm.output.projections,
)
