from rombench.io.provenance import start_job
from rombench.stages.grom import pod_stage

start_job(snakemake.log, snakemake.output, snakemake.threads, snakemake.params, snakemake.config)  # noqa: F821
pod_stage(snakemake.params.scene, snakemake.input[0], snakemake.output[0])  # noqa: F821
