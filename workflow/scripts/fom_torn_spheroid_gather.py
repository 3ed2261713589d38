from rombench.stages.torn_spheroid import fom_torn_spheroid_gather
from rombench.util.logs import setup_logging

setup_logging(snakemake.log)  # noqa: F821
runs = dict(zip(snakemake.params.names, snakemake.input.runs))  # noqa: F821
fom_torn_spheroid_gather(snakemake.params.scene, runs, snakemake.output[0])  # noqa: F821
