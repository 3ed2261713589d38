"""The reduced and surrogate models, independent of any scene: POD (:mod:`~rombench.rom.pod`),
the linearized Galerkin ROM (:mod:`~rombench.rom.grom`), the networks
(:mod:`~rombench.rom.ml`), the POD-RBF NIROM (:mod:`~rombench.rom.nirom`) and the error
measures (:mod:`~rombench.rom.metrics`). They take arrays and return arrays; they read no
config and no file."""
