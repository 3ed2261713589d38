from rombench.stages.stability import stability_stage
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
stability_stage(sm.wildcards.family, sm.params.cfg, dict(sm.input.items()), sm.output[0])
