from rombench.io.provenance import start_job
from rombench.stages.grom import ml_gather

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
ml_gather(
    sm.params.scene,
    sm.input.snapshots,
    list(sm.input.ml),
    list(sm.input.podml),
    sm.output.errors_ml,
    sm.output.errors_podml,
    sm.output.metrics,
)
