# [GROM] issue 19, the reading of the matrix parameter c: the torn_spheroid FOM and G-ROM on
# one fibre set (mu1, 30 pressures, the paper's mesh) with C10 = c / 2 = 3 kPa, the Gasser-Ogden-Holzapfel mu / 2 reading of the paper's c.
# config/c10_half.yaml and config/c10_c.yaml differ in C10 and the study name only; together
# they say whether C10 = c / 2 moves the mesh convergence (Fig. 2) and the per-snapshot
# G-ROM error (Fig. 8) toward the paper's (docs/results.md, "The reading of c"). Run:
#   snakemake results/c10_half/torn_spheroid/grom/errors.csv \
#     results/c10_half/torn_spheroid/fom/mesh_convergence.csv --configfile config/c10_half.yaml --cores 2
# Values not listed here are the schema's defaults, which are config/config.yaml's.
study: c10_half
scenes:
  torn_spheroid:
    methods: [pod, grom, ml, podml]       # the targets above run the FOM, POD and G-ROM only
    material: {C10_mpa: 0.003}
    parameter_sets: {mu1: [35, 35, 55]}   # paper Table 1, the set of Fig. 2 and Fig. 9
    pod: {max_modes: 30}                  # 30 snapshots
    grom: {max_basis: 30}
    ml: {podml_max_basis: 30}
stability: {enabled: false}
