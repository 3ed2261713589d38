"""The hyperelastic solid of [GROM]: 20-node hexahedra (:mod:`~rombench.fom.solid.hexahedra`),
the HGO material (:mod:`~rombench.fom.solid.hgo`), assembly of internal forces, follower
pressure and tangents (:mod:`~rombench.fom.solid.assembly`), the load-path Newton solver
(:mod:`~rombench.fom.solid.newton`) and the torn-spheroid mesh
(:mod:`~rombench.fom.solid.spheroid_mesh`)."""
