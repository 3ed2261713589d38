from rombench.stages.fluid import fom_immersed_wall_family_run
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
fom_immersed_wall_family_run(sm.params.scene, sm.params.run, sm.output[0])
