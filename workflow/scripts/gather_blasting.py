from rombench.logs import setup_logging
from rombench.stages_fluid import gather_blasting

sm = snakemake  # noqa: F821
setup_logging(sm.log)
gather_blasting(sm.params.scene, dict(sm.input.items()), sm.output[0])
