from rombench.stages.spring_chain import snapshots_stage
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
snapshots_stage(sm.params.scene, sm.output[0])
