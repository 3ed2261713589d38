from rombench.io.provenance import start_job
from rombench.stages.fluid import gather_blasting

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
gather_blasting(sm.params.scene, dict(sm.input.items()), sm.output[0])
