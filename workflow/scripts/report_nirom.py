from rombench.logs import setup_logging
from rombench.report_nirom import report

sm = snakemake  # noqa: F821
setup_logging(sm.log)
report(sm.params.scene, sm.params.name, dict(sm.input.items()), dict(sm.output.items()))
