"""rombench: a reproducible benchmark of reduced-order models against ML surrogates.

The library lives here (no Snakemake imports); the workflow in ``workflow/`` calls it.
See ``docs/design.md`` for the layout and the file contracts between stages.
"""

__version__ = "0.1.0"
