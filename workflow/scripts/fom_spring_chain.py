from rombench.fom.spring_chain import snapshots_stage
from rombench.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
snapshots_stage(sm.params.scene, sm.output[0])
