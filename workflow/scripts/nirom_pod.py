from rombench.stages.nirom import pod_stage
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
pod_stage(sm.params.scene, sm.input[0], sm.output.h5)
