"""The study's stages, one module per part: each function reads its inputs (config section,
stored files), runs a FOM or a method, and writes its outputs through :mod:`rombench.io`.
The Snakemake rules and the CLI call these and nothing else. Stages never draw: figures and
tables are :mod:`rombench.report`'s."""
