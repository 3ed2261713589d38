from rombench.io.provenance import start_job
from rombench.stages.stability import stability_stage

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
stability_stage(sm.wildcards.family, sm.params.cfg, dict(sm.input.items()), sm.output[0])
