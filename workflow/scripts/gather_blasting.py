from rombench.stages.fluid import gather_blasting
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
gather_blasting(sm.params.scene, dict(sm.input.items()), sm.output[0])
