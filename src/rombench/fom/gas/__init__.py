"""The compressible gas of [NIROM]: the finite-volume Euler solver
(:mod:`~rombench.fom.gas.euler`), its compiled kernels (:mod:`~rombench.fom.gas.kernels`)
and the exact Riemann solver that tests it (:mod:`~rombench.fom.gas.riemann`)."""
