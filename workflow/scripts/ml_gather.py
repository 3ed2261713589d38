from rombench.stages.grom import ml_gather
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
ml_gather(
    sm.params.scene,
    sm.input.snapshots,
    list(sm.input.ml),
    list(sm.input.podml),
    sm.output.errors_ml,
    sm.output.errors_podml,
    sm.output.metrics,
)
