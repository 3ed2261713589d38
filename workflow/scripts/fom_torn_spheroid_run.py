from rombench.io.provenance import start_job
from rombench.stages.torn_spheroid import fom_torn_spheroid_run

start_job(snakemake.log, snakemake.output, snakemake.threads, snakemake.params, snakemake.config)  # noqa: F821
fom_torn_spheroid_run(snakemake.params.scene, snakemake.wildcards.pset, snakemake.output[0])  # noqa: F821
