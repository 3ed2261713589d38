from rombench.stages.torn_spheroid import mesh_convergence_run
from rombench.util.logs import setup_logging

setup_logging(snakemake.log)  # noqa: F821
mesh_convergence_run(snakemake.params.scene, float(snakemake.wildcards.h), snakemake.output[0])  # noqa: F821
