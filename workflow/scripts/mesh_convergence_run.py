from rombench.io.provenance import start_job
from rombench.stages.torn_spheroid import mesh_convergence_run

start_job(snakemake.log, snakemake.output, snakemake.threads, snakemake.params, snakemake.config)  # noqa: F821
mesh_convergence_run(snakemake.params.scene, float(snakemake.wildcards.h), snakemake.output[0])  # noqa: F821
