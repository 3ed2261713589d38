from rombench.logs import setup_logging
from rombench.study_grom import grom_stage

sm = snakemake  # noqa: F821
setup_logging(sm.log)
grom_stage(sm.params.scene, sm.input.snapshots, sm.input.basis, sm.output.errors, sm.output.metrics)
