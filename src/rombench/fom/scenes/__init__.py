"""The study's scenes, each built from its config section: the static scenes of [GROM]
(:mod:`~rombench.fom.scenes.torn_spheroid`, the toy :mod:`~rombench.fom.scenes.spring_chain`)
and the fluid-solid scenes of [NIROM] (:mod:`~rombench.fom.scenes.immersed_wall`,
:mod:`~rombench.fom.scenes.blasting`)."""
