from pathlib import Path

from rombench import paths
from rombench.io.files import git_commit
from rombench.io.provenance import machine, start_job, tree_state
from rombench.report.reproduce import report

sm = snakemake  # noqa: F821
start_job(sm.log, sm.output, sm.threads, sm.params, sm.config)
report(
    sm.params.sample,
    Path(sm.output.md).parent,
    paths.study(sm.config["study"]),
    sm.output.md,
    sm.output.csv,
    {"commit": (git_commit() or "unknown")[:10], "tree": tree_state(), "machine": machine()},
)
