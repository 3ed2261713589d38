from rombench.logs import setup_logging
from rombench.stages import mesh_convergence_run

setup_logging(snakemake.log)  # noqa: F821
mesh_convergence_run(snakemake.params.scene, float(snakemake.wildcards.h), snakemake.output[0])  # noqa: F821
