from rombench.stages.comparison import networks_stage
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
networks_stage(
    sm.params.scene,
    sm.input.snapshots,
    list(sm.input.folds),
    sm.output.errors,
    sm.output.costs,
    sm.output.selection,
)
