from rombench.stages.fluid import fom_blasting_run
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
fom_blasting_run(sm.params.scene, sm.params.run, sm.output[0])
