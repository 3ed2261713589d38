from rombench.logs import setup_logging
from rombench.study_nirom import pod_stage

sm = snakemake  # noqa: F821
setup_logging(sm.log)
pod_stage(sm.params.scene, sm.input[0], sm.output.h5)
