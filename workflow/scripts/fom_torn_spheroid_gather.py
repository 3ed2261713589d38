from rombench.io.provenance import start_job
from rombench.stages.torn_spheroid import fom_torn_spheroid_gather

start_job(snakemake.log, snakemake.output, snakemake.threads, snakemake.params, snakemake.config)  # noqa: F821
runs = dict(zip(snakemake.params.names, snakemake.input.runs))  # noqa: F821
fom_torn_spheroid_gather(snakemake.params.scene, runs, snakemake.output[0])  # noqa: F821
