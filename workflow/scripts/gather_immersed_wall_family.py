from rombench.stages.fluid import gather_immersed_wall_family
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
gather_immersed_wall_family(sm.params.scene, dict(sm.input.items()), sm.output[0])
