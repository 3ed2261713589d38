"""Every number the two papers publish that the study sets beside its own, with the table
or figure it comes from. Nothing else in the package types a published number.

[GROM]: the torn, fibre-reinforced tube (G-ROM, ML, POD-ML; docs/study.md, part 1).
[NIROM]: POD-RBF NIROM of a gas hitting a solid (docs/study.md, part 2); that paper is an
OCR scan, so its digits are as we read them (docs/study.md says where a reading is ours).
"""

from __future__ import annotations

import numpy as np

#: [GROM] Table 2 (24-core Xeon Gold 6248R, Abaqus + TensorFlow): offline s, online s, error.
GROM_TABLE2 = {
    ("FEM", ""): (3.827e4, np.nan, 0.0),
    ("G-ROM", "l=1"): (0.479, 0.005, 5.095),
    ("G-ROM", "l=11"): (1.641, 0.009, 1.189e-1),
    ("G-ROM", "l=100"): (13.650, 0.112, 9.364e-5),
    ("ML", "8x2"): (104.947, 0.015, 1.069),
    ("ML", "128x2"): (108.181, 0.017, 1.461e-1),
    ("ML", "2048x2"): (476.234, 0.127, 2.785e-1),
    ("POD-ML", "l=11"): (14.919, 0.009, 3.193e-1),
}
#: [GROM] sec. 3.1 / Fig. 6: the basis size at which the RIC (eqs. 4-5) reaches 0.9999.
GROM_RIC_BASIS_SIZE = 42

#: [GROM] Fig. 2: relative difference (%) of the mesh energy from the finest mesh's, by mesh size h (mm).
GROM_MESH_CONVERGENCE_PCT = {1.2: 3.28, 1.4: 17.56, 1.6: 52.68}

#: [NIROM] Table 1 (case 1, 30 modes): relative initial error in %, (mean subtracted, not).
NIROM_TABLE1 = {
    "velocity": (0.159, 0.0088),
    "pressure": (1.76, 0.0149),
    "density": (1.41, 0.0141),
    "solid_fraction": (0.11, 0.0025),
}
#: [NIROM] Table 2: online CPU s per time level, FOM and NIROM.
NIROM_TABLE2 = {
    "immersed_wall": {
        "fom": 4.95120,
        "nirom": 0.00040,
        "projection": 0.0003,
        "interpolation": 0.0001,
    },
    "blasting": {"fom": 224.47059, "nirom": 0.00040},
}
#: [NIROM] Table 3: offline POD s against the number of modes.
NIROM_TABLE3 = {
    "immersed_wall": {12: 17.93, 18: 18.11, 30: 18.53},
    "blasting": {6: 146.85, 12: 150.65, 50: 166.66},
}
#: [NIROM] Table 4: offline POD s against the number of snapshots.
NIROM_TABLE4 = {
    "immersed_wall": {50: 1.25, 100: 4.41, 200: 17.93},
    "blasting": {50: 9.39, 100: 38.40, 200: 150.65},
}
#: [NIROM] Figs. 12 (case 1b: pressure RMSE below 2 with 12 modes, correlation above 0.9955)
#: and 24 (case 2b: correlation above 0.935), as the text states them.
NIROM_ROLLOUT_CLAIMS = {
    "immersed_wall": {"case": "1b", "rmse_below": 2.0, "correlation_above": 0.9955},
    "blasting": {"case": "2b", "correlation_above": 0.935},
}
#: The [NIROM] figures of each fluid scene (cases 1a-1b: Figs. 3-12; cases 2a-2c: 13-26).
NIROM_FIGURES = {"immersed_wall": "Figs. 3-12", "blasting": "Figs. 13-26"}
