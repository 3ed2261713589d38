from rombench.logs import setup_logging
from rombench.study_nirom import case_stage

sm = snakemake  # noqa: F821
setup_logging(sm.log)
case_stage(sm.params.scene, sm.input[0], sm.params.case, sm.output.h5)
