# An overlay, not a study: the reproduction sample. Given after the paper config, it reruns
# a declared sample of paper-size jobs in a scratch study (results/reproduce/) and compares
# each output with the committed one (results/paper/), writing results/paper/reproduce.md:
#   snakemake reproduce --cores 2 --configfile config/config.yaml config/reproduce.yaml
# Run it from a clean tree (the table records the commit and whether the tree was clean).
# Each tolerance is relative, per value: the FOM, POD and the G-ROM are deterministic
# (LAPACK and the sparse LU in one thread), so 1e-10 leaves room for BLAS summation order
# only; the Galerkin ROMs (Newton on the reduced system, ECSW weights by NNLS) are as
# deterministic, 1e-10 too; the baselines (GPR and RBF fits from seeded starts), the NIROM
# and the prediction fold (RBF roll-outs, which amplify a difference step by step) are
# deterministic on one machine, 1e-8 for another processor of the same kind. The seeded
# networks (torch, float32, one thread, deterministic algorithms) give the same bytes on
# one machine; on another processor a different summation order in float32 is amplified
# by 1024 epochs of Adam, so 1e-5 claims the same machine kind, not any machine.
study: reproduce
# the networks: of Table 2's eight architectures only 128 x 2 (its 10 folds; the seed does
# not depend on which architectures are listed, so each fold trains as in the study)
scenes:
  torn_spheroid:
    ml:
      architectures: [[128, 2]]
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
    - quantity: "one Galerkin fold: the unreduced and ECSW ROMs on leave_one_set_out fold 6 (mu7), per-snapshot errors"
      file: torn_spheroid/comparison/leave_one_set_out/galerkin/fold6_errors.csv
      keys: [method, variant, basis_size, snapshot]
      values: [e]
      rtol: 1.0e-10
    - quantity: "the same fold's ECSW selection (cells, faces) and Newton iterations"
      file: torn_spheroid/comparison/leave_one_set_out/galerkin/fold6_costs.csv
      keys: [method, variant, basis_size]
      values: [n_cells, n_faces, iterations, failed_paths, condition]
      rtol: 1.0e-10
    - quantity: "one prediction fold: immersed_wall leave_one_run_out fold 3 (p116), every candidate's final and mean errors and its inner score"
      file: immersed_wall/prediction/leave_one_run_out/fold3.csv
      keys: [method, transform, basis_size]
      values: [level_reached, error_final_pressure, error_final_velocity, error_mean_pressure, error_mean_velocity, inner_error]
      rtol: 1.0e-8
    - quantity: "the paper-recipe ML 128 x 2, every kfold fold: per-snapshot errors"
      file: torn_spheroid/ml/errors.csv
      rows: {width: 128, depth: 2}
      keys: [width, depth, fold, snapshot]
      values: [e]
      rtol: 1.0e-5
    - quantity: "the paper-recipe POD-ML, every kfold fold and basis size: per-snapshot errors"
      file: torn_spheroid/podml/errors.csv
      keys: [basis_size, fold, snapshot]
      values: [e]
      rtol: 1.0e-5
