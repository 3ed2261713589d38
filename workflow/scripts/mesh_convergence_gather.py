from rombench.logs import setup_logging
from rombench.stages import mesh_convergence_gather

setup_logging(snakemake.log)  # noqa: F821
mesh_convergence_gather(
    snakemake.params.scene, list(snakemake.input.runs), snakemake.output.csv, snakemake.output.png  # noqa: F821
)
