from rombench.io.provenance import start_job
from rombench.stages.nirom import case_stage

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
case_stage(sm.params.scene, sm.input[0], sm.params.case, sm.output.h5)
