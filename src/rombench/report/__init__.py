"""Figures and tables, drawn from stored results only (:mod:`~rombench.report.draw` is the
registry of drawing jobs). A report reads files; it never runs a stage, a FOM or a model.
The papers' published numbers are in :mod:`~rombench.report.paper`."""
