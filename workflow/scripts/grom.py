from rombench.stages.grom import grom_stage
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
grom_stage(
    sm.params.scene,
    sm.input.snapshots,
    sm.input.basis,
    sm.output.errors,
    sm.output.metrics,
    sm.output.projections,
)
