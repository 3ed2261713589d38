from rombench.logs import setup_logging
from rombench.report_fluid import fields_figure

sm = snakemake  # noqa: F821
setup_logging(sm.log)
fields_figure(sm.input[0], list(sm.params.times), sm.output[0], sm.params.title,
              sm.params.get("run", 0))
