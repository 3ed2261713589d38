from rombench.logs import setup_logging
from rombench.study_grom import pod_stage

setup_logging(snakemake.log)  # noqa: F821
pod_stage(snakemake.params.scene, snakemake.input[0], snakemake.output[0])  # noqa: F821
