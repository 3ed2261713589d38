from rombench.io.provenance import start_job
from rombench.stages.fluid import fom_immersed_wall_run

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
fom_immersed_wall_run(sm.params.scene, sm.output[0])
