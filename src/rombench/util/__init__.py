"""Helpers every layer may use: timing (:mod:`~rombench.util.timing`), logging
(:mod:`~rombench.util.logs`) and progress bars (:mod:`~rombench.util.progress`)."""
