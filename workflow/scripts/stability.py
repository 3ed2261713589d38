from rombench.logs import setup_logging
from rombench.study_stability import stability_stage

sm = snakemake  # noqa: F821
setup_logging(sm.log)
stability_stage(sm.params.cfg, sm.input.immersed_wall, dict(sm.output.items()),
                sm.input.get("torn_spheroid"))
