from rombench.stages.grom import nodal_error_stage
from rombench.util.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
nodal_error_stage(
    sm.params.scene,
    sm.input.snapshots,
    sm.input.basis,
    list(sm.input.ml),
    list(sm.input.podml),
    sm.output.fields,
    list(sm.output.vtu),
)
