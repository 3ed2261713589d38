from rombench.io.provenance import start_job
from rombench.stages.spring_chain import snapshots_stage

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
snapshots_stage(sm.params.scene, sm.output[0])
