# An overlay, not a study: the reproduction sample. Given after the paper config, it reruns
# a declared sample of paper-size jobs in a scratch study (results/reproduce/) and compares
# each output with the committed one (results/paper/), writing results/paper/reproduce.md:
#   snakemake reproduce --cores 2 --configfile config/config.yaml config/reproduce.yaml
# Run it from a clean tree (the table records the commit and whether the tree was clean).
# Each tolerance is relative, per value: the FOM, POD and the G-ROM are deterministic
# (LAPACK and the sparse LU in one thread), so 1e-10 leaves room for BLAS summation order
# only; the baselines (GPR and RBF fits from seeded starts) and the NIROM (an RBF roll-out)
# are deterministic on one machine, 1e-8 for another processor of the same kind.
study: reproduce
reproduce:
  of: paper
  sample:
    - quantity: the G-ROM's per-snapshot errors, l = 1..100, both loads (FOM of all 8 sets, POD)
      file: torn_spheroid/grom/errors.csv
      keys: [variant, basis_size, snapshot]
      values: [e, condition_number]
      rtol: 1.0e-10
      atol: 1.0e-15   # e is a squared relative error: at l = 100 it is 2e-11, near round-off
    - quantity: the G-ROM against its projections, E per basis size (the POD basis's floor)
      file: torn_spheroid/grom/projections.csv
      keys: [solution, variant, basis_size]
      values: [E_euclidean, E_energy, max_condition]
      rtol: 1.0e-10
    - quantity: the comparison's baselines on pressure_extrapolation (every candidate, test rows)
      file: torn_spheroid/comparison/pressure_extrapolation/errors.csv
      keys: [method, variant, basis_size, fold, snapshot]
      values: [e]
      rtol: 1.0e-8
    - quantity: "[NIROM] case 1b on immersed_wall: E and the correlations"
      file: immersed_wall/nirom/1b.csv
      keys: [variant, basis_size, error_kind]
      values: [error]
      rtol: 1.0e-8
