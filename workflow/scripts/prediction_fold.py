from rombench.stages.prediction import fold_stage
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
fold_stage(
    sm.wildcards.scene,
    sm.params.scene,
    sm.input[0],
    sm.wildcards.split,
    int(sm.wildcards.fold),
    sm.output.h5,
)
