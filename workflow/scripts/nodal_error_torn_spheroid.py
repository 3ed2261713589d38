from rombench.io.provenance import start_job
from rombench.stages.grom import nodal_error_stage

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
nodal_error_stage(
    sm.params.scene,
    sm.input.snapshots,
    sm.input.basis,
    list(sm.input.ml),
    list(sm.input.podml),
    sm.output.fields,
    list(sm.output.vtu),
)
