from rombench.logs import setup_logging
from rombench.stages_fluid import fom_immersed_wall_run

sm = snakemake  # noqa: F821
setup_logging(sm.log)
fom_immersed_wall_run(sm.params.scene, sm.output[0])
