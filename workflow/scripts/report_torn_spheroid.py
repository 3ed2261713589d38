from rombench.report_grom import report

from rombench.logs import setup_logging

sm = snakemake  # noqa: F821
setup_logging(sm.log)
report(sm.params.scene, sm.params.study, dict(sm.input.items()), dict(sm.output.items()))
