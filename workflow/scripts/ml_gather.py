from rombench.logs import setup_logging
from rombench.study_grom import ml_gather

sm = snakemake  # noqa: F821
setup_logging(sm.log)
ml_gather(sm.params.scene, sm.input.snapshots, list(sm.input.ml), list(sm.input.podml),
          sm.output.errors_ml, sm.output.errors_podml, sm.output.metrics)
