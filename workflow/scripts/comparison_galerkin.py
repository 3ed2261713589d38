from rombench.stages.galerkin import galerkin_fold_stage
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
galerkin_fold_stage(
    sm.params.scene,
    sm.input[0],
    sm.wildcards.split,
    int(sm.wildcards.fold),
    sm.output.errors,
    sm.output.costs,
)
