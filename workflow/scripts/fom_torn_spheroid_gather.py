from rombench.logs import setup_logging
from rombench.stages import fom_torn_spheroid_gather

setup_logging(snakemake.log)  # noqa: F821
runs = dict(zip(snakemake.params.names, snakemake.input.runs))  # noqa: F821
fom_torn_spheroid_gather(snakemake.params.scene, runs, snakemake.output[0])  # noqa: F821
