"""Gas and solid together ([NIROM] sec. 2.3): the immersed-body coupling
(:mod:`~rombench.fom.coupling.immersed`) and the time loop of a fluid-solid run with its
outputs and checkpoints (:mod:`~rombench.fom.coupling.fluid_solid`)."""
