from rombench.logs import setup_logging
from rombench.study_stability import stability_stage

sm = snakemake  # noqa: F821
setup_logging(sm.log)
stability_stage(sm.wildcards.family, sm.params.cfg, dict(sm.input.items()), sm.output[0])
