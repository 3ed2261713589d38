from rombench.stages.grom import pod_stage
from rombench.util.logs import setup_logging

setup_logging(snakemake.log)  # noqa: F821
pod_stage(snakemake.params.scene, snakemake.input[0], snakemake.output[0])  # noqa: F821
