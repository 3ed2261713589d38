from rombench.stages.comparison import baselines_stage
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
baselines_stage(
    sm.params.scene,
    sm.input[0],
    sm.wildcards.split,
    sm.output.errors,
    sm.output.costs,
    sm.output.selection,
)
