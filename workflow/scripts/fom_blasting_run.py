from rombench.logs import setup_logging
from rombench.stages_fluid import fom_blasting_run

sm = snakemake  # noqa: F821
setup_logging(sm.log)
fom_blasting_run(sm.params.scene, sm.params.run, sm.output[0])
