from rombench.stages.torn_spheroid import fom_torn_spheroid_run
from rombench.util.logs import setup_logging

setup_logging(snakemake.log)  # noqa: F821
fom_torn_spheroid_run(snakemake.params.scene, snakemake.wildcards.pset, snakemake.output[0])  # noqa: F821
