from rombench.stages.nirom import case_stage
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
case_stage(sm.params.scene, sm.input[0], sm.params.case, sm.output.h5)
