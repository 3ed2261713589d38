# Smoke study: the torn_spheroid pipeline end to end on a coarse mesh and a short sweep,
# for CI (.ci/run) and a first look. Outputs go to results/smoke/. Values not listed here
# take the schema defaults (src/rombench/config.schema.yaml), which are the paper's.

study: smoke

scenes:
  torn_spheroid:
    methods: [pod, grom, ml, podml]

    mesh:
      h_mm: 2.0                           # coarse: about 1/4 of the paper's mesh size in cells
      intorder: 4                         # as the paper study (27 points, like C3D20)

    parameter_sets:                       # first three of paper Table 1
      mu1: [35, 35, 55]
      mu2: [35, 35, 65]
      mu3: [25, 25, 65]

    pressures_kpa: [12.5, 25.0, 37.5, 50.0, 62.5, 75.0]

    mesh_convergence:
      parameter_set: mu1
      pressure_kpa: 75.0
      h_mm: [2.4, 2.0]

    pod:
      max_modes: 12

    grom:
      max_basis: 12
      timing_snapshots: 2
      timing_repeats: 3

    ml:
      architectures: [[8, 2], [32, 2]]
      podml_max_basis: 12
      epochs: 100
      folds: 2                            # 2 x 9 rows: every kfold job of the pipeline, fewest
      converged: {epochs: 400, patience: 50}   # the converged recipe of the comparison, short

    comparison:
      methods: [pod_rbf, pod_gpr, pod_load, pod_nearest]   # pod_nearest: docs/extending.md's example
      train_max: 50.0                     # pressure_extrapolation: 12 training rows
      basis_sizes: [1, 2, 5, 8]           # kfold trains on 9 rows (2 folds of 18)
      ml_architectures: [[32, 2]]
      recipes: [converged]                # paper recipe: kfold only (the Table 2 jobs; on the
                                          # splits: tests/test_spring_chain.py), 8 jobs fewer
      galerkin: {basis_sizes: [2, 5, 10], taus: [1.0e-2, 1.0e-3],
                 splits: [pressure_extrapolation]}   # one job (kfold: tests/test_galerkin.py;
                                          # leave_one_set_out: the paper study)

    nodal_error:                          # Fig. 9 on the smoke sweep's lowest and a high pressure
      pressures_kpa: [12.5, 50.0]
      basis_size: 6
      ml_architecture: [32, 2]

  immersed_wall:                          # [NIROM] case 1 on a quarter of the cells, to t = 0.2
    grid: {nx: 86, ny: 22}
    solid: {nx: 4, ny: 12}
    time: {t_end: 0.2, output_interval: 0.002}
    figure_times: [0.1, 0.2]
    nirom:
      cases:
        1a: {centering: mean, modes: [6, 12]}
        1b: {centering: nomean, modes: [6, 12]}
        1c: {centering: meanlast, modes: [6, 12]}
      pod_cost: {modes: [6, 12], snapshots: [25, 50, 100], base_modes: 6, base_snapshots: 100}
      timing_repeats: 3
    family: {p080: 80.0, p116: 116.5, p150: 150.0, p200: 200.0}   # 4 runs: 2 interpolating folds
    prediction: {basis_sizes: [3, 6], transforms: [none], time_runs: [p116], gpr_restarts: 0,
                 timing_repeats: 2,       # log transform: tests/test_prediction.py
                 podml: {architecture: [32, 2], epochs: 200, patience: 50}}
  blasting:                               # [NIROM] case 2 on a 44 x 44 grid, first 16 ms
    grid: {nx: 44, ny: 44}
    rock: {n_around: 24, n_radial: 6}
    runs: {base: 1000.0, train_328: 328.0, train_723: 723.24, test_465: 464.95}
    training_runs: [train_328, train_723]
    test_runs: [test_465]
    time: {t_end: 0.016, output_interval: 0.0008}
    figure_times: [0.004, 0.016]
    nirom:
      cases:
        2a: {centering: mean, modes: [6]}
        2b: {centering: nomean, modes: [3, 6]}
        2c: {centering: nomean, modes: [6], train: [train_328, train_723], predict: test_465,
             figure_times: [0.012]}
      probe: [1.5, 1.6333]
      pod_cost: {modes: [3, 6], snapshots: [10, 21], base_modes: 6, base_snapshots: 21}
      timing_repeats: 3
    prediction: {basis_sizes: [3, 6], transforms: [none], gpr_restarts: 0, timing_repeats: 2,
                 splits: [leave_one_run_out, time_extrapolation, nirom_case],
                 podml: {architecture: [32, 2], epochs: 200, patience: 50}}

stability:                                # reduced: a few load steps, short training
  torn_spheroid: {pressures_kpa: [25.0, 50.0, 75.0], h_fine_mm: 1.6, snapshot_sets: 1,
                  basis_sizes: [3, 11], variants: [baseline, k1x10, reduced_quadrature,
                  fine_mesh]}                 # D = 0.0005 fails after 150 s of bisections: paper study only
  ml: {epochs: 64, seeds: 3, architectures: [[8, 2], [128, 2]]}
  nirom: {factors: [0.01, 0.1, 1.0]}
  fluid: {ratios: [1.0e+2, 1.0e+5], grid: 32, n_around: 16, n_radial: 4}
  memorisation: {perturbations: [-0.05, 0.01], modes: 2, blasting_run: train_328,
                 blasting: {grid: 24, n_around: 16, n_radial: 4, t_end: 0.008}}
