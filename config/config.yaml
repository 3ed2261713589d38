# The full study at the papers' sizes (the default config of the workflow).
# Validated against src/rombench/config.schema.yaml. Every parameter of the torn_spheroid
# study is written out here (a test checks they equal the schema's defaults); the fluid
# scenes list what defines them, the rest (NIROM, stability settings) are the schema's
# defaults. Each value says where it comes from:
#   paper    = [GROM] (the reference is in docs/study.md)
#   study    = docs/study.md, our documented reading or choice for the scene
#   ours     = an implementation choice of rombench, not in either paper
# Units: mm, N, MPa (material), kPa (pressure), degrees (fibre angles).

study: paper                              # ours: outputs go to results/paper/

scenes:
  torn_spheroid:
    methods: [pod, grom, ml, podml]       # paper: POD, G-ROM, ML and POD-ML (sec. 2.2-2.4)

    geometry:
      axial_semi_axis_mm: 10.0            # docs/study.md (paper gives it only in Fig. 1)
      equatorial_semi_axis_mm: 4.5        # docs/study.md (paper gives it only in Fig. 1)
      wall_thickness_mm: 0.6              # docs/study.md (paper gives it only in Fig. 1)
      truncation: 0.8                     # docs/study.md: ends cut at 80 % of the axial semi-axis
      tear_length_mm: 5.0                 # paper sec. 2.1: elliptical tear 5 mm long (axial)
      tear_width_mm: 1.08                 # paper sec. 2.1: 1.08 mm wide at mid-span (hoop)

    mesh:
      h_mm: 1.0                           # paper sec. 2.1: converged mesh size h = 1 mm
      cell_type: hexahedron20             # paper: C3D20 quadratic hexahedra
      layers: 1                           # docs/study.md: one element through the wall thickness
      intorder: 4                         # docs/study.md: 27 Gauss points per element, like C3D20

    material:                             # compressible HGO, Abaqus form (docs/study.md)
      C10_mpa: 0.006                      # paper: c = 6 kPa
      k1_mpa: 15.0                        # paper: k1 = 15 MPa
      k2: 15.0                            # paper: k2 = 15
      D_per_mpa: 0.05                     # paper: D = 0.05 (unit MPa^-1 is docs/study.md's reading)
      kappa: 0.25                         # paper: kappa = 0.25

    parameter_sets:                       # paper Table 1: (beta_d, beta_m, beta_p) in degrees
      mu1: [35, 35, 55]
      mu2: [35, 35, 65]
      mu3: [25, 25, 65]
      mu4: [35, 25, 55]
      mu5: [25, 35, 55]
      mu6: [35, 25, 65]
      mu7: [25, 35, 65]
      mu8: [25, 25, 55]

    # paper sec. 2.1: p1 = 2.5 kPa to p30 = 75 kPa in steps of 2.5 kPa (8 x 30 = 240 snapshots)
    pressures_kpa: [2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0, 22.5, 25.0,
                    27.5, 30.0, 32.5, 35.0, 37.5, 40.0, 42.5, 45.0, 47.5, 50.0,
                    52.5, 55.0, 57.5, 60.0, 62.5, 65.0, 67.5, 70.0, 72.5, 75.0]

    newton:                               # paper: Newton-Raphson (Abaqus); settings are ours
      rtol: 1.0e-10                       # ours: residual norm relative to the external load norm
      max_iterations: 30                  # ours
      max_bisections: 8                   # ours: load-step halvings when Newton fails
      line_search: true                   # ours

    mesh_convergence:                     # paper sec. 2.1 and Fig. 2
      parameter_set: mu1                  # paper: mu1 only
      pressure_kpa: 75.0                  # paper: p30 = 75 kPa
      h_mm: [2.0, 1.8, 1.6, 1.4, 1.2, 1.0]  # paper: 2 mm down to 1 mm in steps of 0.2 mm

    pod:                                  # paper sec. 2.2 (method of snapshots) and eq. 17 (SVD)
      method: svd                         # ours: thin SVD (same basis, better conditioned)
      max_modes: 100                      # paper: l = 1..100
      ric_level: 0.9999                   # paper sec. 3.2: RIC 0.9999 reached at l = 42

    grom:                                 # paper sec. 2.2, eq. 8
      max_basis: 100                      # paper: l = 1..100
      loads: [consistent, external]       # docs/study.md: f = K u (paper's eq. 1) and the external load
      timing_snapshots: 3                 # ours: online time of every l measured on 3 snapshots
      timing_repeats: 3                   # ours: median of 3 repeats after a warm-up

    comparison:                           # ours: the fair comparison (docs/study.md, comparison)
      splits: [kfold, leave_one_set_out, pressure_extrapolation]
      train_max: 50.0                     # pressure_extrapolation: train on p <= 50 kPa, test above
      basis_sizes: [1, 2, 5, 11, 20, 50, 100]   # candidates of every POD method
      methods: [pod_rbf, pod_gpr, pod_load]     # the interpolation baselines
      selection:                          # chosen in each fold on its training rows (rombench.rom.selection)
        inner_folds: 5                    # kfold: inner 5-fold of the training rows
        validation_band: 0.3333333333333333   # pressure_extrapolation: the top third of trained loads
        paper_recipe: {ml_architecture: [128, 2], podml_basis_size: 11}  # no validation rows: the paper's
      rbf:                                # candidates; smoothing and shape by Rippa's LOO / leave-one-set-out
        kernels: [thin_plate_spline, gaussian]
        smoothing: [0.0, 1.0e-10, 1.0e-8, 1.0e-6, 1.0e-4, 1.0e-2, 1.0, 100.0]
        epsilon: [0.03125, 0.0625, 0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0]
      gpr:                                # candidates; hyperparameters by marginal likelihood
        sharing: [shared]                 # per_coefficient: 100 processes a fit, cluster work (docs/results.md)
        normalize_y: [false, true]
        restarts: 5                       # seeded optimiser restarts
        noise_bounds: [1.0e-12, 1.0e-4]   # of the scaled variance: the snapshots are noise-free
      recipes: [paper, converged]         # the networks by the paper's recipe and by ml.converged
      ml_architectures: [[128, 2]]        # ML on every split (a cluster: every ml.architectures one)
      galerkin:                           # ours: nonlinear POD-Galerkin, unreduced and ECSW (issue 17)
        splits: [leave_one_set_out, pressure_extrapolation]   # a cluster: add kfold (10 jobs
                                          # of about 35 min each: 8 load paths per fold)
        basis_sizes: [5, 11, 20, 50, 100]
        taus: [1.0e-2, 1.0e-3, 1.0e-4]
    ml:                                   # paper sec. 2.3-2.4
      architectures: [[8, 2], [32, 2], [128, 2], [512, 2], [2048, 2], [128, 3], [128, 4], [128, 5]]
      podml_architecture: [128, 2]        # paper: POD-ML with LS = 128, ND = 2
      podml_max_basis: 100                # paper: l = 1..100
      epochs: 1024                        # paper: 1024 epochs, full batch
      learning_rate: 0.001                # ours: TensorFlow's Adam default (paper does not say)
      folds: 10                           # paper: 10-fold cross validation
      seed: 0                             # ours
      dtype: float32                      # ours: TensorFlow's default precision
      device: cpu                         # ours: cpu, cuda or auto (cuda where present)
      timing_repeats: 5                   # ours: median of 5 timed predictions after a warm-up
      converged:                          # ours: the comparison's networks trained to convergence
        epochs: 8000                      # at most; Adam, learning rate 1e-3 decaying to ...
        final_learning_rate: 1.0e-5
        validation_fraction: 0.1          # of each fold's training rows, for early stopping
        patience: 400                     # epochs without a new least validation loss

    table2:                               # paper Table 2: its rows (and every network above)
      grom_basis_sizes: null              # paper: G-ROM with l = 1, 11, 100 (null: those)
      podml_basis_sizes: null             # paper: POD-ML with l = 11 (null: that)

    nodal_error:                          # paper Fig. 9: mu1 (the first parameter set)
      pressures_kpa: [2.5, 55.0]          # paper: p1 = 2.5 and p22 = 55 kPa
      basis_size: 11                      # paper: G-ROM and POD-ML with l = 11
      ml_architecture: [128, 2]           # paper: ML with LS = 128, ND = 2

  immersed_wall:                          # [NIROM] case 1 (non-dimensional; docs/study.md)
    methods: [pod, nirom, prediction]     # paper: POD per variable, POD-RBF NIROM; ours: prediction
    domain: {width: 4.0, height: 1.0}     # docs/study.md: our reading of the scan (4 x 1)
    grid: {nx: 172, ny: 43}               # ours: 7396 cells, dx = dy = 1/43 (paper: 7500 nodes)
    gas: {gamma: 1.4, gas_constant: 1.0, viscosity: 0.0, prandtl: 0.72}  # paper: gamma 1.4, inviscid
    initial:
      interface_x: 1.5                    # paper: high-pressure gas for 0 < x < 1.5
      high: {density: 8.0, pressure: 116.5}   # paper
      low: {density: 1.5, pressure: 1.0}      # paper
    boundaries: {left: wall, right: open, bottom: wall, top: wall}  # docs/study.md
    solid:
      x_centre: 2.0                       # docs/study.md: beam at the bottom centre
      width: 0.2                          # docs/study.md (unreadable in the scan)
      height: 0.6                         # docs/study.md (unreadable in the scan)
      nx: 8                               # ours: 8 x 24 squares, 384 triangles
      ny: 24
      density: 100.0                      # paper: solid density 100
      youngs_modulus: 1.0e+4              # ours: the paper gives none; the beam bends visibly by t = 0.8
      poisson_ratio: 0.3                  # ours
      fracture: false                     # paper case 1: no fracture
      joints:                             # ours (unused while fracture is off, except the penalty)
        penalty: 1.0e+5
        tensile_strength: 50.0
        cohesion: 100.0
        friction_angle_deg: 30.0
        fracture_energy: 1.0
        softening: calibrated
    coupling: {relaxation_time: 1.0e-4, samples: 4}   # ours: Brinkman eta; 4 x 4 samples per cell; solid_safety 0.8 (schema)
    scheme: {limiter: minmod, rk_order: 2, cfl: 0.4, backend: numba, flux: hllc_hlle}  # ours
    time: {t_end: 0.8, output_interval: 0.001}        # paper: t in [0, 0.8], dt = 0.001 (801 snapshots)
    figure_times: [0.3, 0.8]              # paper Figs. 4-5

  blasting:                               # [NIROM] case 2: rock blasting (SI units)
    methods: [pod, nirom, prediction]
    domain: {width: 3.0, height: 3.0}     # docs/study.md: our reading (a 2 m block in a 3 m box)
    grid: {nx: 66, ny: 66}                # ours, reduced: 4356 cells (paper: 48600 nodes; 220 x 220
                                          # is the paper-size grid, hours per run: docs/results.md)
    gas: {gamma: 1.4, gas_constant: 287.05, viscosity: 0.1, prandtl: 0.72}  # paper: viscosity 0.1 Pa s
    ambient: {pressure: 101325.0, temperature: 273.15}     # paper
    borehole: {radius: 0.2, temperature: 1000.0}           # paper
    runs:                                 # explosive pressure, MPa (paper: 1e9 Pa; case 2c as printed)
      base: 1000.0
      train_328: 328.0
      train_387: 387.45
      train_672: 671.58
      train_723: 723.24
      test_465: 464.95
    training_runs: [train_328, train_387, train_672, train_723]
    test_runs: [test_465]
    figure_run: base
    boundaries: {left: open, right: open, bottom: open, top: open}   # ours: the gas leaves the box
    rock:
      half_width: 1.0
      n_around: 48                        # ours, reduced: O-grid 48 x 12 quads, 1152 triangles
      n_radial: 12                        # (paper: 16200 = our 180 x 45)
      density: 2340.0                     # paper
      youngs_modulus: 2.65e+10            # paper (our reading)
      poisson_ratio: 0.25                 # ours
      fracture: true                      # paper
      contact: true                       # ours: fragments do not pass through each other
      held_outer_edge: true               # ours: the block sits in rock
      damping_ratio: 0.1                  # ours: of critical for an element of damping_length,
      damping_length: 0.065               # the median of this mesh: one viscosity (docs/study.md)
      joints:
        penalty: 2.0e+10                  # paper (our reading)
        tensile_strength: 4.0e+6          # paper
        cohesion: 1.4e+7                  # paper: shear strength
        friction_angle_deg: 30.0          # ours
        fracture_energy: 20.0             # paper (our reading)
        softening: calibrated
    coupling: {relaxation_time: 1.0e-4, samples: 9, seal: true, margin: 0.25, solid_safety: 0.8}  # ours
                                          # (9 x 9 samples per cell: docs/results.md, fracture)
    scheme: {limiter: minmod, rk_order: 2, cfl: 0.4, backend: numba, flux: hllc_hlle}  # ours
    time: {t_end: 0.2, output_interval: 0.0008}   # paper: 250 snapshots every 8e-4 s
    figure_times: [0.04, 0.16]                    # paper Figs. 9-10
    prediction:                                   # ours: the splits and case 2c's figure
      splits: [leave_one_run_out, time_extrapolation, nirom_case]   # nirom_case: 2c's runs
      figure_run: test_465
