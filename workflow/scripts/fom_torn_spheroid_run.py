from rombench.logs import setup_logging
from rombench.stages import fom_torn_spheroid_run

setup_logging(snakemake.log)  # noqa: F821
fom_torn_spheroid_run(snakemake.params.scene, snakemake.wildcards.pset, snakemake.output[0])  # noqa: F821
