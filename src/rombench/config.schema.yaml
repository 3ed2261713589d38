# JSON Schema of the rombench study configuration (config/config.yaml, config/smoke.yaml).
#
# Validated at start-up by rombench.config.validate_config, which also fills every
# `default` below into the config (so a config may omit e.g. `newton`) and runs the checks
# JSON Schema cannot express (pressures strictly increasing, mesh_convergence naming an
# existing parameter set, distinct mesh sizes). Every object has additionalProperties:
# false, so a misspelt key fails instead of being silently ignored.
#
# Units: mm, N, MPa (material), kPa (luminal pressure), degrees (fibre angles).
# Adding a scene = adding one property block under `scenes` (and its $defs entry).
$schema: "https://json-schema.org/draft/2020-12/schema"
$id: "https://rombench.invalid/schemas/config.schema.yaml"
title: rombench study configuration
type: object
additionalProperties: false
required: [study, scenes]
properties:
  study:
    description: Name of the study; outputs go to results/{study}/.
    type: string
    pattern: "^[a-z0-9_]+$"
  reproduce:
    description: >-
      The reproduction sample (config/reproduce.yaml; rombench.report.reproduce): the
      files this study reruns and compares with the committed study `of`, each row by row
      on its keys, its values within the relative tolerance rtol; `snakemake reproduce`
      writes results/{of}/reproduce.md.
    type: object
    additionalProperties: false
    required: [of, sample]
    properties:
      of:
        description: The committed study compared against (results/{of}/).
        type: string
        pattern: "^[a-z0-9_]+$"
      sample:
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [quantity, file, keys, values, rtol]
          properties:
            quantity: {type: string, minLength: 1}
            file:
              description: A CSV file, relative to the study's folder.
              type: string
              pattern: "^[A-Za-z0-9_./-]+[.]csv$"
            keys: {type: array, minItems: 1, items: {type: string}}
            values: {type: array, minItems: 1, items: {type: string}}
            rtol: {type: number, minimum: 0}
            atol: {type: number, minimum: 0, default: 0}
            rows:
              description: >-
                Compare only the rows whose columns equal these values (a file of which
                the sample reruns a part, e.g. one architecture's networks).
              type: object
              minProperties: 1
              additionalProperties: {type: [string, number, boolean]}
  scenes:
    description: One entry per scene to run; a scene not listed is not run.
    type: object
    additionalProperties: false
    minProperties: 1
    properties:
      torn_spheroid:
        $ref: "#/$defs/torn_spheroid"
      immersed_wall:
        $ref: "#/$defs/immersed_wall"
      blasting:
        $ref: "#/$defs/blasting"
      spring_chain:
        $ref: "#/$defs/spring_chain"
  stability:
    description: >-
      The stability stage (snakemake stability; rombench.stages.stiff_cases): stiff and extreme
      cases, each measured with a verdict, in results/{study}/stability/.
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        type: boolean
        default: true
      pod:
        description: Method of snapshots against SVD on a spectrum spanning 10^-decades.
        type: object
        additionalProperties: false
        default: {}
        properties:
          n_values: {type: integer, minimum: 2, default: 4000}
          n_snapshots: {type: integer, minimum: 2, default: 60}
          decades: {type: number, exclusiveMinimum: 0, default: 14}
      nirom:
        description: >-
          RBF shape parameter sweep (factor x the mean distance of the training states;
          ridge off and on) and a roll-out twice as long as its training window, on one
          case of the immersed_wall scene.
        type: object
        additionalProperties: false
        default: {}
        properties:
          case: {type: string, default: 1b}
          modes: {type: integer, minimum: 1, default: 12}
          factors:
            type: array
            minItems: 1
            items: {$ref: "#/$defs/positive_number"}
            default: [0.01, 0.03, 0.1, 0.3, 1.0, 3.0]
          ridges:
            type: array
            minItems: 1
            items: {type: number, minimum: 0}
            default: [0.0, 1.0e-8]
      memorisation:
        description: >-
          Does a map trained on one run follow a change of its initial state (issue 18)? The
          FOM is run again with the driver's pressure and density times 1 + each
          perturbation (immersed_wall: the left state; blasting: the borehole of
          blasting_run, on the grid and window of `blasting`), and each formulation, fitted
          on the unchanged run with the scene's prediction settings, is rolled out from the
          changed start (rombench.stages.prediction.memorisation_rows).
        type: object
        additionalProperties: false
        default: {}
        properties:
          scenes:
            type: array
            items: {enum: [immersed_wall, blasting]}
            default: [immersed_wall, blasting]
          perturbations:
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: -1, not: {const: 0}}
            default: [-0.05, -0.01, 0.01, 0.05]
          formulations:
            type: array
            minItems: 1
            items: {enum: [map_paper, map, map_rollout]}
            default: [map_paper, map_rollout]
          modes: {type: integer, minimum: 1, default: 12}
          blasting_run: {type: string, default: train_387}
          blasting:
            description: >-
              The blasting runs' grid (cells a side), rock O-grid and window: the issue's
              measurement grid (44 x 44), not the scene's, over 48 ms (61 levels: the
              tailed map of 12 modes per variable needs at least 50 training pairs).
            type: object
            additionalProperties: false
            default: {}
            properties:
              grid: {type: integer, minimum: 8, default: 44}
              n_around: {type: integer, minimum: 4, default: 24}
              n_radial: {type: integer, minimum: 1, default: 6}
              t_end: {$ref: "#/$defs/positive_number", default: 0.048}
      torn_spheroid:
        description: >-
          Stiff variants of the [GROM] FOM: k1 x 10, k2 x 2, kappa = 0, D = 0.0005 (with the
          study's and a relaxed Newton tolerance), the pressures doubled, a finer mesh, and
          reduced (2 x 2 x 2) quadrature at the study's D and at D = 0.0005 (the locking
          check). Newton is reported on parameter_set; the G-ROM is built from the
          variant's own snapshots over the first snapshot_sets parameter sets.
        type: object
        additionalProperties: false
        default: {}
        properties:
          parameter_set: {type: string, default: mu1}
          h_mm: {$ref: "#/$defs/positive_number", default: 2.0}
          h_fine_mm: {$ref: "#/$defs/positive_number", default: 1.2}
          pressures_kpa:
            description: "The load path; null: the scene's pressures_kpa."
            type: [array, "null"]
            minItems: 2
            items: {$ref: "#/$defs/positive_number"}
            default: null
          snapshot_sets:
            description: "How many of the scene's parameter sets feed the G-ROM; null: all."
            type: [integer, "null"]
            minimum: 1
            default: null
          relaxed_rtol:
            description: "Newton rtol of the relaxed near-incompressible variant."
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 1.0e-8
          basis_sizes:
            type: array
            minItems: 1
            items: {type: integer, minimum: 1}
            default: [3, 11, 100]
          galerkin_tau:
            description: >-
              The ECSW tolerance of the nonlinear POD-Galerkin ROM on each variant (beside
              it unreduced, at every basis_sizes size): parameter_set held out, the basis
              and weights from the other snapshot sets.
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 1.0e-3
          variants:
            description: "Which variants to run (rombench.stages.stability.VARIANTS); null: all."
            type: [array, "null"]
            minItems: 1
            uniqueItems: true
            items:
              enum: [baseline, k1x10, k2x2, kappa0, D0005, D0005_relaxed, reduced_quadrature,
                     D0005_reduced_quadrature, pressures_doubled, fine_mesh]
            default: null
      ml:
        description: >-
          The [GROM] network (family ml) and POD-ML at podml_basis_size (family podml) on
          fold 0 of torn_spheroid: scaled against unscaled data, float32 against float64,
          and the spread over seeds.
        type: object
        additionalProperties: false
        default: {}
        properties:
          architectures:
            type: array
            minItems: 1
            items:
              type: array
              items: {type: integer, minimum: 1}
              minItems: 2
              maxItems: 2
            default: [[8, 2], [128, 2], [2048, 2]]
          epochs: {type: integer, minimum: 1, default: 256}
          podml_basis_size:
            description: "POD basis size l of the POD-ML family (paper Table 2: 11)."
            type: integer
            minimum: 1
            default: 11
          seeds: {type: integer, minimum: 2, default: 5}
      fluid:
        description: >-
          Explosive pressure ratios (borehole / ambient) in the blasting geometry, closed
          box (walls), fracture on, on a small grid.
        type: object
        additionalProperties: false
        default: {}
        properties:
          ratios:
            type: array
            minItems: 1
            items: {type: number, minimum: 1}
            default: [1.0e+2, 1.0e+3, 1.0e+4, 1.0e+5]
          grid: {type: integer, minimum: 8, default: 44}
          n_around: {type: integer, minimum: 4, default: 24}
          n_radial: {type: integer, minimum: 1, default: 6}
          t_end: {$ref: "#/$defs/positive_number", default: 0.002}

$defs:
  positive_number:
    type: number
    exclusiveMinimum: 0

  rbf_selection:
    enum: [leave_one_out, leave_one_set_out]

  gas_state:
    type: object
    additionalProperties: false
    required: [density, pressure]
    properties:
      density:
        $ref: "#/$defs/positive_number"
      pressure:
        $ref: "#/$defs/positive_number"

  energy_budget:
    description: >-
      The coupled run's energy budget (rombench.fom.coupling.budget): the stored, dissipated
      and outflowing energy over the initial energy, checked at every output.
    type: object
    additionalProperties: false
    default: {}
    properties:
      tolerance:
        description: A budget further than this from 1 is a warning in the run's log.
        $ref: "#/$defs/positive_number"
        default: 0.02
      stop_ratio:
        description: >-
          A run whose energy exceeds this multiple of its initial energy stops with an
          error (and writes no snapshots).
        type: number
        exclusiveMinimum: 1
        default: 1.5

  boundary_kind:
    description: >-
      wall (slip, adiabatic), open (transmissive: ghosts copy the edge cell), far_field
      (characteristic condition against the scene's ambient gas at rest; blasting only),
      periodic (on both opposite sides).
    enum: [wall, open, far_field, periodic]

  flow_scheme:
    description: Finite-volume scheme (rombench.fom.gas.euler); ours, documented in docs/study.md.
    type: object
    additionalProperties: false
    default: {}
    properties:
      limiter:
        enum: [minmod, vanleer, mc, none]
        default: minmod
      rk_order:
        enum: [1, 2, 3]
        default: 2
      cfl:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.4
      backend:
        description: numpy (the reference) or numba (the same fluxes compiled, faster).
        enum: [numpy, numba]
        default: numba
      flux:
        description: >-
          hllc everywhere, or hllc_hlle: HLLE on the faces beside a strong grid-aligned
          shock that runs across them (no odd-even decoupling, the carbuncle of HLLC;
          rombench.fom.gas.euler.hlle_faces).
        enum: [hllc, hllc_hlle]
        default: hllc_hlle

  nirom_case:
    description: >-
      One [NIROM] case: a centering, the basis sizes (modes per variable) to run, the runs
      it trains on and the run it predicts (blasting; immersed_wall has one run, `base`).
    type: object
    additionalProperties: false
    required: [centering, modes]
    properties:
      centering:
        enum: [mean, nomean, meanlast]
      modes:
        type: array
        minItems: 1
        items:
          type: integer
          minimum: 1
      train:
        description: Runs to train on (default [base]).
        type: array
        minItems: 1
        items:
          type: string
        default: [base]
      predict:
        description: Run to predict from its initial condition (default base).
        type: string
        default: base
      figure_times:
        description: Times of the field figure (default the section's figure_times).
        type: array
        items:
          type: number
          minimum: 0

  fluid_prediction:
    description: >-
      Prediction on a fluid scene (rombench.stages.prediction): the [NIROM] map and its
      parametric formulations on splits over the scene's runs and in time, each scored
      beside the nearest training run, the linear interpolation of the FOM fields in the
      parameter and the projection floor of its basis.
    type: object
    additionalProperties: false
    default: {}
    properties:
      splits:
        description: >-
          leave_one_run_out: one fold per run, trained on the others (the folds at the two
          ends of the parameter range extrapolate and are reported apart);
          time_extrapolation: each of time_runs trained on the first time_fraction of its
          window and predicted to its end; nirom_case: each nirom case with training runs
          of its own and another run to predict (blasting's 2c, the paper's predictive
          case), every formulation on the case's training runs.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          enum: [leave_one_run_out, time_extrapolation, nirom_case]
        default: [leave_one_run_out, time_extrapolation]
      formulations:
        description: >-
          map_paper: x^n = f(x^{n-1}) as [NIROM] (the nirom section's sigma rule, no tail,
          its range check); map: the same map with sigma chosen by Rippa's leave-one-out
          error, the ridge and a degree-1 polynomial tail; map_rollout: as map, sigma and
          ridge chosen by the roll-outs of the training runs (rollout_factors x ridges);
          map_parametric: x^n = f(x^{n-1}, mu), chosen as map_rollout; pod_i_linear and
          pod_i_gpr: the POD coefficients of each time level interpolated in mu, linearly
          or by a Gaussian process; pod_ml: the coefficients as one network of (t, mu)
          (the [GROM] POD-ML with the converged recipe, podml) (the run splits only, as
          map_parametric: the time split trains on one run).
        type: array
        minItems: 1
        uniqueItems: true
        items:
          enum: [map_paper, map, map_rollout, map_parametric, pod_i_linear, pod_i_gpr, pod_ml]
        default: [map_paper, map, map_rollout, map_parametric, pod_i_linear, pod_i_gpr, pod_ml]
      transforms:
        description: >-
          Pointwise transform of pressure and density before the POD: none, or log (both
          are positive; the reconstruction is exponentiated back).
        type: array
        minItems: 1
        uniqueItems: true
        items:
          enum: [none, log]
        default: [none, log]
      basis_sizes:
        description: Modes per variable (a variable with fewer non-zero modes keeps those).
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: integer
          minimum: 1
        default: [6, 12, 24, 50]
      centering:
        description: Snapshot centering of every POD basis (rombench.rom.pod).
        enum: [mean, nomean, meanlast]
        default: mean
      time_fraction:
        description: The share of a time_runs window that time_extrapolation trains on.
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.5
      time_runs:
        description: The runs time_extrapolation predicts (each on its own).
        type: array
        minItems: 1
        items:
          type: string
        default: [base]
      sigma_factors:
        description: >-
          Candidate shape parameters of map and map_parametric, as factors of the mean
          pairwise distance of the training states; the one with the least leave-one-out
          error (Rippa's closed form) is used.
        type: array
        minItems: 1
        items:
          $ref: "#/$defs/positive_number"
        default: [0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0]
      ridge:
        description: Ridge term lambda of map ((A + lambda I) on the kernel block).
        type: number
        minimum: 0
        default: 1.0e-8
      rollout_factors:
        description: >-
          Candidate shape parameters of map_rollout and map_parametric (factors of the mean
          pairwise distance), each tried with every one of ridges.
        type: array
        minItems: 1
        items:
          $ref: "#/$defs/positive_number"
        default: [0.5, 2.0]
      ridges:
        description: >-
          Candidate ridges of map_rollout and map_parametric (a ridge of 1e-8, near
          interpolation, made every map with a tail diverge within 8 to 40 levels on
          immersed_wall; 1e-4 to 1e-1 reached every level).
        type: array
        minItems: 1
        items:
          type: number
          minimum: 0
        default: [1.0e-6, 1.0e-4, 1.0e-2]
      mu_weight:
        description: >-
          map_parametric: the parameter's input coordinate is its standardised value times
          mu_weight times the standard deviation of the state coordinates.
        $ref: "#/$defs/positive_number"
        default: 1.0
      figure_run:
        description: >-
          The held-out run whose pressure fields the figure prediction_fields draws (FOM,
          the paper's map, the best formulation): of nirom_case where that is a split, else
          of leave_one_run_out; null: the interpolating fold of the median parameter.
        type: [string, "null"]
        default: null
      podml:
        description: >-
          pod_ml's network and recipe: the [GROM] sigmoid network (rombench.rom.ml) of the
          inputs (t, mu), trained as the converged recipe of the static comparison (Adam
          from learning_rate decaying to final_learning_rate over at most epochs, the
          inner fold's training run held back (validation_fraction of the training levels
          on a fold with no inner fold), the weights of the least validation loss kept,
          stopping after patience epochs without a new least), each coefficient
          standardised on its own.
        type: object
        additionalProperties: false
        default: {}
        properties:
          architecture:
            type: array
            minItems: 2
            maxItems: 2
            items: {type: integer, minimum: 1}
            default: [128, 2]
          epochs: {type: integer, minimum: 1, default: 8000}
          learning_rate: {$ref: "#/$defs/positive_number", default: 1.0e-3}
          final_learning_rate: {$ref: "#/$defs/positive_number", default: 1.0e-5}
          validation_fraction:
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 0.1
          patience: {type: integer, minimum: 1, default: 400}
          seed: {type: integer, minimum: 0, default: 0}
      gpr_restarts:
        description: Optimiser restarts of each time level's Gaussian process (pod_i_gpr).
        type: integer
        minimum: 0
        default: 2
      timing_repeats:
        description: Repeats of each timed online call (the least CPU time is kept).
        type: integer
        minimum: 1
        default: 5

  nirom_section:
    description: >-
      The POD-RBF NIROM of [NIROM] (Algorithms 2-4; rombench.rom.nirom): its cases, the RBF
      shape-parameter rule, scaling and solver, and what the figures and tables show.
    type: object
    additionalProperties: false
    default: {}
    properties:
      stride:
        description: Every stride-th FOM snapshot is a NIROM time level.
        type: integer
        minimum: 1
        default: 1
      cases:
        type: object
        minProperties: 1
        propertyNames:
          pattern: "^[a-z0-9_]+$"
        additionalProperties:
          $ref: "#/$defs/nirom_case"
        default: {a: {centering: mean, modes: [12]}, b: {centering: nomean, modes: [12]}}
      sigma:
        description: >-
          Shape parameter rule of the Gaussian RBF (rombench.rom.nirom.shape_parameter):
          {rule: fixed, value: s}, {rule: mean_distance, factor: c} or
          {rule: max_min_distance, factor: c}. Default: 0.1 times the mean pairwise
          distance of the training states (cond(A) 1 to 1e8 on both scenes and every
          reconstructive roll-out completes; factor 1 gives cond 1e11 to 1e12 and
          roll-outs that leave the training range within 10 to 30 levels; the largest
          nearest-neighbour distance works on immersed_wall but not on blasting, whose
          states crowd at late times).
        type: object
        required: [rule]
        properties:
          rule:
            enum: [fixed, mean_distance, max_min_distance]
          value:
            $ref: "#/$defs/positive_number"
          factor:
            $ref: "#/$defs/positive_number"
        additionalProperties: false
        default: {rule: mean_distance, factor: 0.1}
      scaling:
        description: Coefficient scaling before the RBF (none, std per variable, minmax per coefficient).
        enum: [none, std, minmax]
        default: std
      ridge:
        description: Ridge term lambda of (A + lambda I) w = y (0 in the paper).
        type: number
        minimum: 0
        default: 0.0
      solver:
        enum: [cholesky, lu]
        default: cholesky
      pod_method:
        description: >-
          POD by the method of snapshots (eigenproblem of the n x n correlation matrix;
          the cheap one when values >> snapshots) or a thin SVD (rombench.rom.pod).
        enum: [snapshots, svd]
        default: snapshots
      range_tol:
        description: >-
          A roll-out state outside the training inputs' range widened by this fraction of
          its width stops the roll-out (null: no check).
        type: [number, "null"]
        minimum: 0
        default: 0.5
      probe:
        description: Point (x, y) of the velocity time series (Fig. 13); null for none.
        type: [array, "null"]
        items:
          type: number
        minItems: 2
        maxItems: 2
        default: null
      pod_cost:
        description: Tables 3 and 4 (offline POD cost against modes and against snapshots).
        type: object
        additionalProperties: false
        default: {}
        properties:
          modes:
            type: array
            items: {type: integer, minimum: 1}
            minItems: 1
            default: [12, 18, 30]
          snapshots:
            type: array
            items: {type: integer, minimum: 2}
            minItems: 1
            default: [50, 100, 200]
          base_modes:
            type: integer
            minimum: 1
            default: 12
          base_snapshots:
            type: integer
            minimum: 2
            default: 200
      timing_repeats:
        type: integer
        minimum: 1
        default: 7

  joint_law:
    description: FEMDEM joints (docs/study.md appendix, [NIROM] eq. 12); SI or non-dimensional.
    type: object
    additionalProperties: false
    default: {}
    properties:
      penalty:
        $ref: "#/$defs/positive_number"
        default: 1.0e+5
      tensile_strength:
        $ref: "#/$defs/positive_number"
        default: 50.0
      cohesion:
        $ref: "#/$defs/positive_number"
        default: 100.0
      friction_angle_deg:
        type: number
        minimum: 0
        exclusiveMaximum: 90
        default: 30.0
      fracture_energy:
        $ref: "#/$defs/positive_number"
        default: 1.0
      softening:
        enum: [calibrated, published]
        default: calibrated

  immersed_wall:
    description: >-
      [NIROM] case 1: a shock tube with a solid beam standing on its floor (non-dimensional;
      docs/study.md scene immersed_wall).
    type: object
    additionalProperties: false
    properties:
      methods:
        type: array
        uniqueItems: true
        minItems: 1
        items:
          enum: [pod, nirom, prediction]
        default: [pod, nirom, prediction]
      domain:
        type: object
        additionalProperties: false
        default: {}
        properties:
          width:
            $ref: "#/$defs/positive_number"
            default: 4.0
          height:
            $ref: "#/$defs/positive_number"
            default: 1.0
      grid:
        description: Finite-volume cells (the paper's snapshots hold 7500 values per variable).
        type: object
        additionalProperties: false
        default: {}
        properties:
          nx:
            type: integer
            minimum: 4
            default: 172
          ny:
            type: integer
            minimum: 4
            default: 43
      gas:
        type: object
        additionalProperties: false
        default: {}
        properties:
          gamma:
            type: number
            exclusiveMinimum: 1
            default: 1.4
          gas_constant:
            $ref: "#/$defs/positive_number"
            default: 1.0
          viscosity:
            type: number
            minimum: 0
            default: 0.0
          prandtl:
            $ref: "#/$defs/positive_number"
            default: 0.72
      initial:
        type: object
        additionalProperties: false
        default: {}
        properties:
          interface_x:
            $ref: "#/$defs/positive_number"
            default: 1.5
          high:
            $ref: "#/$defs/gas_state"
            default: {density: 8.0, pressure: 116.5}
          low:
            $ref: "#/$defs/gas_state"
            default: {density: 1.5, pressure: 1.0}
      boundaries:
        type: object
        additionalProperties: false
        default: {}
        properties:
          left:
            $ref: "#/$defs/boundary_kind"
            default: wall
          right:
            $ref: "#/$defs/boundary_kind"
            default: open
          bottom:
            $ref: "#/$defs/boundary_kind"
            default: wall
          top:
            $ref: "#/$defs/boundary_kind"
            default: wall
      solid:
        description: The beam, clamped at its foot; linear triangles on an nx x ny grid.
        type: object
        additionalProperties: false
        default: {}
        properties:
          x_centre:
            $ref: "#/$defs/positive_number"
            default: 2.0
          width:
            $ref: "#/$defs/positive_number"
            default: 0.2
          height:
            $ref: "#/$defs/positive_number"
            default: 0.6
          nx:
            type: integer
            minimum: 1
            default: 8
          ny:
            type: integer
            minimum: 1
            default: 24
          density:
            $ref: "#/$defs/positive_number"
            default: 100.0
          youngs_modulus:
            $ref: "#/$defs/positive_number"
            default: 1.0e+4
          poisson_ratio:
            type: number
            minimum: 0
            exclusiveMaximum: 0.5
            default: 0.3
          damping_ratio:
            description: >-
              Viscous element damping as a fraction of critical (Munjiza 2004, sec. 4.4:
              eta = 2 xi h sqrt(E rho); rombench.fom.fdem.damping_forces). Ours: the papers
              give none; 0 keeps the elements elastic.
            type: number
            minimum: 0
            maximum: 1
            default: 0.0
          damping_length:
            description: >-
              Element size (m) at which damping_ratio is the fraction of critical: one
              viscosity eta = 2 xi L sqrt(E rho) for every element, the same on any mesh.
              null (default): each element's own size (Munjiza's form; the damping of a
              given wavelength then falls as the mesh is refined).
            type: [number, "null"]
            exclusiveMinimum: 0
            default: null
          contact:
            description: Penalty contact between fragments (needs fracture to matter).
            type: boolean
            default: false
          fracture:
            description: Joints may break (off in the paper's case 1).
            type: boolean
            default: false
          joints:
            $ref: "#/$defs/joint_law"
            default: {penalty: 1.0e+5, tensile_strength: 50.0, cohesion: 100.0,
                      friction_angle_deg: 30.0, fracture_energy: 1.0, softening: calibrated}
      coupling:
        type: object
        additionalProperties: false
        default: {}
        properties:
          relaxation_time:
            description: Brinkman relaxation time eta of the immersed-body source.
            $ref: "#/$defs/positive_number"
            default: 1.0e-4
          samples:
            description: Sample points per cell and direction for the solid fraction.
            type: integer
            minimum: 1
            default: 4
          seal:
            description: >-
              Make the faces between cells the solid covers completely impermeable: no mass
              or energy, a slip wall on each side whose pressure difference acts on the solid
              (no seepage through the body; rombench.fom.coupling.immersed).
            type: boolean
            default: false
          margin:
            description: >-
              Coverage tolerance in sample spacings: a sample this close to a triangle is
              in it, so joints open to the gas only beyond twice that gap.
            type: number
            minimum: 0
            maximum: 0.5
            default: 0.25
          crack_pressure:
            description: >-
              The gas pressure (over the ambient one, where the scene has one; absolute
              otherwise) as a traction on both faces of every broken joint that has opened
              to the gas: the gas pushes a crack's faces apart and gives up the work it does
              (rombench.fom.coupling.immersed.crack_load). Without it the gas in a crack
              acts on the rock only through the relaxation, a force spread over the cell
              that pushes both faces the same way.
            type: boolean
            default: true
          solid_safety:
            description: >-
              Solid step as a fraction of the solid's explicit limit (fdem.stable_time_step:
              the largest stable step of its stiffest and most damped modes, computed);
              the solid keeps its own clock of steps of this one size
              (rombench.fom.coupling.immersed.Coupling). 0.8 (0.41 of the h_min / c
              estimate used before) closes every family run's budget to 2e-5; 0.97 inverts
              triangles. (Sub-steps that followed the gas steps, dt / ceil(dt / dt_solid),
              needed a fifth of the limit: above it the left pressures 150 to 200 made 1.2
              to 3 times the initial energy, the gas steps shortened to land on the output
              times pumping the beam's modes near omega dt_out = pi; docs/results.md.)
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.8
      scheme:
        $ref: "#/$defs/flow_scheme"
        default: {}
      budget:
        $ref: "#/$defs/energy_budget"
        default: {}
      time:
        type: object
        additionalProperties: false
        default: {}
        properties:
          t_end:
            $ref: "#/$defs/positive_number"
            default: 0.8
          output_interval:
            description: Snapshots at t = 0, dt_out, 2 dt_out, ... t_end.
            $ref: "#/$defs/positive_number"
            default: 0.001
      nirom:
        $ref: "#/$defs/nirom_section"
        default:
          stride: 4
          cases:
            1a: {centering: mean, modes: [12, 18, 30]}
            1b: {centering: nomean, modes: [12, 18, 30]}
            1c: {centering: meanlast, modes: [12, 18, 30]}
      family:
        description: >-
          The parametric immersed_wall family of the prediction study: run name -> the left
          state's pressure (initial.high.pressure; every other setting as the scene's), one
          FOM job per run, gathered into family/snapshots.h5. The paper's case-1 run (116.5)
          is among them.
        type: object
        propertyNames:
          pattern: "^[a-z][a-z0-9_]*$"
        additionalProperties:
          $ref: "#/$defs/positive_number"
        default: {p050: 50.0, p075: 75.0, p100: 100.0, p116: 116.5, p150: 150.0, p175: 175.0,
                  p200: 200.0}
      prediction:
        $ref: "#/$defs/fluid_prediction"
        default: {time_runs: [p116]}
      figure_times:
        description: Times of the field figure (paper Figs. 4-5 at 0.3 and 0.8).
        type: array
        minItems: 1
        items:
          type: number
          minimum: 0
        default: [0.3, 0.8]

  static_pod:
    description: POD of the displacement snapshots ([GROM] eqs. 4-5 and 17).
    type: object
    additionalProperties: false
    default: {}
    properties:
      method:
        enum: [svd, snapshots]
        default: svd
      max_modes:
        type: integer
        minimum: 1
        default: 100
      ric_level:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.9999

  static_grom:
    description: Linearized G-ROM ([GROM] eq. 8), basis sizes 1..max_basis.
    type: object
    additionalProperties: false
    default: {}
    properties:
      max_basis:
        type: integer
        minimum: 1
        default: 100
      loads:
        type: array
        minItems: 1
        uniqueItems: true
        items:
          enum: [consistent, external]
        default: [consistent, external]
      petrov_galerkin_max_condition:
        description: >-
          Largest condition number of the Petrov-Galerkin normal equations
          (K Psi)^T K Psi q = (K Psi)^T f (grom/projections.csv) whose rows are "ok"; a
          row above it keeps its number and names the condition in its status.
        type: number
        exclusiveMinimum: 1
        default: 1.0e+14
      timing_snapshots:
        description: Snapshots on which the online time of every basis size is measured.
        type: integer
        minimum: 1
        default: 3
      timing_repeats:
        type: integer
        minimum: 1
        default: 3

  static_table2:
    description: >-
      The rows of [GROM] Table 2 (a report setting: changing it redraws the table and
      reruns no model). Every trained network of ml.architectures has its row.
    type: object
    additionalProperties: false
    default: {}
    properties:
      grom_basis_sizes:
        description: >-
          The G-ROM basis sizes, each at most grom.max_basis; null: the paper's (1, 11,
          100) that are at most grom.max_basis, and grom.max_basis.
        type: [array, "null"]
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 1}
        default: null
      podml_basis_sizes:
        description: >-
          The POD-ML basis sizes, each at most ml.podml_max_basis; null: the paper's 11 if
          it is at most ml.podml_max_basis, else ml.podml_max_basis.
        type: [array, "null"]
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 1}
        default: null

  static_comparison:
    description: >-
      The fair comparison (rombench.stages.comparison): the interpolation baselines and
      the projection floor on splits that test prediction, beside the networks.
    type: object
    additionalProperties: false
    default: {}
    properties:
      splits:
        description: >-
          kfold (the networks' shuffled folds), leave_one_set_out (each parameter set
          held out with all its loads), pressure_extrapolation (train on loads <=
          train_max, test above).
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [kfold, leave_one_set_out, pressure_extrapolation]}
        default: [kfold, leave_one_set_out, pressure_extrapolation]
      train_max:
        description: >-
          pressure_extrapolation trains on the snapshots whose load (the last parameter)
          is at most this, in the load's unit.
        type: [number, "null"]
        default: null
      basis_sizes:
        description: POD basis sizes of every POD method (at most the training rows of a fold).
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 1}
        default: [1, 2, 5, 11, 20, 50, 100]
      methods:
        description: >-
          The interpolation baselines: pod_rbf and pod_gpr (the coefficients in the
          inputs), pod_load ([GROM] Remark 2.2: the coefficients as a cubic RBF of the
          projected load, the unseen load interpolated linearly in the inputs;
          rombench.rom.pod_load), pod_nearest (the nearest training snapshot in the
          unit-box inputs, rombench.rom.pod_nearest: the baseline a user tries first, and
          docs/extending.md's example; not in the paper study's list yet).
        type: array
        uniqueItems: true
        items: {enum: [pod_rbf, pod_gpr, pod_load, pod_nearest]}
        default: [pod_rbf, pod_gpr, pod_load]
      pod_load:
        description: POD-load ([GROM] Remark 2.2; rombench.rom.pod_load).
        type: object
        additionalProperties: false
        default: {}
        properties:
          smoothing:
            description: >-
              Smoothing of the cubic RBF of the coefficients in the projected load (0:
              the interpolant of the remark; a basis size whose interpolation matrix is
              singular is then a failed row).
            type: number
            minimum: 0
            default: 0.0
      networks:
        description: >-
          Train the networks on the predictive splits too (ML: ml_architectures; POD-ML
          where the scene's methods have it), one job per fold and network; false: there
          the baselines alone are compared, the networks stay on kfold.
        type: boolean
        default: true
      recipes:
        description: >-
          The network training recipes compared: paper ([GROM]'s, the ml section; on
          kfold these are the Table 2 jobs) and converged (ml.converged: more epochs, a
          decaying learning rate, early stopping on validation rows, POD-ML's
          coefficients standardised one by one), each on every split.
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [paper, converged]}
        default: [paper, converged]
      ml_architectures:
        description: >-
          The ML networks (width, depth) trained on the comparison's splits by every
          recipe, beside POD-ML (ml.podml_architecture) where the scene's methods have
          podml; the paper recipe's kfold networks are every ml.architectures one.
        type: array
        items:
          type: array
          minItems: 2
          maxItems: 2
          items: {type: integer, minimum: 1}
        default: [[128, 2]]
      rbf:
        type: object
        additionalProperties: false
        default: {}
        properties:
          kernels:
            type: array
            minItems: 1
            uniqueItems: true
            items: {enum: [thin_plate_spline, gaussian]}
            default: [thin_plate_spline, gaussian]
          smoothing:
            description: Candidates, chosen per basis size by leave-one-out (rombench.rom.pod_rbf).
            type: array
            minItems: 1
            items: {type: number, minimum: 0}
            default: [0.0, 1.0e-10, 1.0e-8, 1.0e-6, 1.0e-4, 1.0e-2, 1.0, 100.0]
          epsilon:
            description: >-
              Gaussian shape candidates (inputs scaled to the unit box). A choice at an end
              of the grid is reported as such (tables/comparison_selection).
            type: array
            minItems: 1
            items: {$ref: "#/$defs/positive_number"}
            default: [0.03125, 0.0625, 0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0]
          max_condition:
            description: A candidate whose system has a larger condition number is skipped.
            $ref: "#/$defs/positive_number"
            default: 1.0e+14
          selection:
            description: >-
              Per split, how smoothing and shape are chosen inside a fold's training rows:
              leave_one_out (each row, Rippa's closed form) or leave_one_set_out (each
              training parameter set with all its loads, Rippa's block form; leave_one_out
              where too few sets are left to fix the degree-1 tail). The defaults match
              the split's task: a row between seen ones on kfold, an unseen set or beyond
              the seen loads on the others (both measured: docs/results.md).
            type: object
            additionalProperties: false
            default: {}
            properties:
              kfold: {$ref: "#/$defs/rbf_selection", default: leave_one_out}
              leave_one_set_out: {$ref: "#/$defs/rbf_selection", default: leave_one_set_out}
              pressure_extrapolation:
                $ref: "#/$defs/rbf_selection"
                default: leave_one_set_out
      gpr:
        type: object
        additionalProperties: false
        default: {}
        properties:
          sharing:
            description: >-
              Candidates: shared (one kernel for every coefficient, their marginal
              likelihoods summed) and per_coefficient (one process per POD coefficient: L
              optimisations a fit, so at paper size with restarts it is cluster work).
            type: array
            minItems: 1
            uniqueItems: true
            items: {enum: [per_coefficient, shared]}
            default: [shared]
          normalize_y:
            description: >-
              Candidates: false (the coefficients divided by one overall scale, so the
              first ones dominate a shared kernel) and true (each coefficient centred and
              standardised, scikit-learn's normalize_y); chosen by the inner split.
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: boolean}
            default: [false, true]
          restarts:
            description: Extra seeded random starts of the marginal-likelihood optimiser.
            type: integer
            minimum: 0
            default: 5
          noise_bounds:
            description: >-
              Bounds of the white-noise variance, in units of the scaled coefficients'
              variance: the snapshots are noise-free, so the upper bound must not let the
              noise absorb a coefficient's signal.
            type: array
            minItems: 2
            maxItems: 2
            items: {$ref: "#/$defs/positive_number"}
            default: [1.0e-12, 1.0e-4]
      selection:
        description: >-
          How each fold chooses every method's configuration on its training rows only
          (rombench.rom.selection): an inner split of the same kind as the outer one.
        type: object
        additionalProperties: false
        default: {}
        properties:
          inner_folds:
            description: kfold's inner k-fold of an outer fold's training rows.
            type: integer
            minimum: 2
            default: 5
          validation_band:
            description: >-
              pressure_extrapolation's inner split: the fraction of the distinct training
              loads (the highest) validated, trained on the loads below (the outer test
              band is 10 of the paper's 30 loads).
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 0.3333333333333333
          paper_recipe:
            description: >-
              The paper recipe keeps no validation rows, so its networks are not chosen in
              the folds: the configuration reported is fixed a priori, the paper's (ML
              LS x ND as its Fig. 9, POD-ML with l as its Table 2).
            type: object
            additionalProperties: false
            default: {}
            properties:
              ml_architecture:
                type: array
                minItems: 2
                maxItems: 2
                items: {type: integer, minimum: 1}
                default: [128, 2]
              podml_basis_size: {type: integer, minimum: 1, default: 11}
      seed: {type: integer, default: 0}
      timing_repeats:
        description: Online time per snapshot, median of this many repeats after a warm-up.
        type: integer
        minimum: 1
        default: 3
      galerkin:
        description: >-
          The nonlinear POD-Galerkin ROM (rombench.stages.galerkin), unreduced and with
          ECSW hyper-reduction, on the splits named here; one job per fold. Every held-out
          load path is solved from zero with the set's own material: predictive.
        type: object
        additionalProperties: false
        default: {}
        properties:
          splits:
            description: >-
              The comparison splits the ROM runs on. kfold is cluster work at paper size:
              each fold solves every parameter set's path (measured cost: docs/results.md).
            type: array
            uniqueItems: true
            items: {enum: [kfold, leave_one_set_out, pressure_extrapolation]}
            default: [leave_one_set_out, pressure_extrapolation]
          basis_sizes:
            description: POD basis sizes (at most the training rows of a fold).
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: integer, minimum: 1}
            default: [5, 11, 20, 50, 100]
          unreduced:
            description: >-
              Also solve without hyper-reduction (every Newton iteration assembles the
              full residual and tangent: the online cost of the mesh).
            type: boolean
            default: true
          taus:
            description: ECSW training tolerances, ||G xi - b|| <= tau ||b|| (rombench.rom.ecsw).
            type: array
            uniqueItems: true
            items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
            default: [1.0e-2, 1.0e-3, 1.0e-4]
          sampling:
            description: >-
              What ECSW samples: cells (Farhat et al.'s elements) and/or quadrature points
              (rombench.rom.galerkin.PointHyperReducedSystem), each at every tau.
            type: array
            uniqueItems: true
            items: {enum: [cells, points]}
            default: [cells, points]
          points_max_basis:
            description: >-
              Point sampling at the basis sizes up to this only: its NNLS has one column
              per quadrature point (13284 at paper size) and its cost grows fast with l
              (measured at tau = 1e-3: 7 s at l = 20, 59 s at l = 50; docs/results.md).
            type: integer
            minimum: 1
            default: 20

  static_ml:
    description: Dense networks ([GROM] sec. 2.3-2.4) and their k-fold cross validation.
    type: object
    additionalProperties: false
    default: {}
    properties:
      architectures:
        description: "[width LS, depth ND] of every ML network."
        type: array
        minItems: 1
        items:
          type: array
          minItems: 2
          maxItems: 2
          items:
            type: integer
            minimum: 1
        default: [[8, 2], [32, 2], [128, 2], [512, 2], [2048, 2], [128, 3], [128, 4], [128, 5]]
      podml_architecture:
        type: array
        minItems: 2
        maxItems: 2
        items:
          type: integer
          minimum: 1
        default: [128, 2]
      podml_max_basis:
        type: integer
        minimum: 1
        default: 100
      timing_repeats:
        description: Repeats of the timed online prediction (the median is kept).
        type: integer
        minimum: 1
        default: 5
      epochs:
        type: integer
        minimum: 1
        default: 1024
      learning_rate:
        $ref: "#/$defs/positive_number"
        default: 0.001
      folds:
        type: integer
        minimum: 2
        default: 10
      seed:
        type: integer
        minimum: 0
        default: 0
      dtype:
        enum: [float32, float64]
        default: float32
      device:
        description: >-
          Where the networks train (rombench.rom.ml.resolve_device): cpu; cuda (refused
          where torch.cuda.is_available() is False); auto, cuda where available, else cpu.
          The trained network predicts on the CPU either way, so online times stay CPU
          times; fold files and metrics.csv record the device (cuda: with the GPU's name).
        enum: [cpu, cuda, auto]
        default: cpu
      converged:
        description: >-
          The converged recipe of the fair comparison (ours, beyond [GROM];
          rombench.rom.ml.TrainSettings): Adam from ml.learning_rate decaying
          geometrically to final_learning_rate over decay_epochs (null: over epochs) and
          held there, validation_fraction of the training rows held back and the weights
          of the least validation loss kept, stopping after patience epochs without a new
          least or at the cap, epochs.
        type: object
        additionalProperties: false
        default: {}
        properties:
          epochs: {type: integer, minimum: 1, default: 8000}
          final_learning_rate: {$ref: "#/$defs/positive_number", default: 1.0e-5}
          decay_epochs: {type: [integer, "null"], minimum: 1, default: null}
          validation_fraction:
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 0.1
          patience: {type: integer, minimum: 1, default: 400}
          ml_output_scaling:
            description: global (one scale, as the paper) or per_output (each dof its own).
            enum: [global, per_output]
            default: global
          podml_output_scaling:
            enum: [global, per_output]
            default: per_output

  spring_chain:
    description: >-
      The toy static scene of docs/extending.md (rombench.fom.scenes.spring_chain):
      n springs in series, node 0 held, a force at the last node; spring j has stiffness
      k0 (1 + a s_j + b s_j^2) at its midpoint s_j, (a, b) a parameter set. Closed form:
      u_i = P sum_{j <= i} 1 / k_j.
    type: object
    additionalProperties: false
    properties:
      methods:
        type: array
        uniqueItems: true
        minItems: 1
        items:
          enum: [pod, grom, ml, podml]
        default: [pod, grom, ml, podml]
      n_springs:
        type: integer
        minimum: 1
        default: 40
      stiffness:
        description: k0 (N/m).
        $ref: "#/$defs/positive_number"
        default: 2.0
      parameter_sets:
        description: "(a, b) of the stiffness profile, per named set."
        type: object
        minProperties: 1
        additionalProperties:
          type: array
          minItems: 2
          maxItems: 2
          items:
            type: number
        default:
          s1: [0.0, 0.0]
          s2: [1.0, 0.0]
          s3: [0.0, 2.0]
          s4: [-0.5, 1.0]
          s5: [2.0, -1.0]
          s6: [0.5, 0.5]
      loads:
        description: End forces P (N) of every parameter set, strictly increasing.
        type: array
        minItems: 1
        items:
          $ref: "#/$defs/positive_number"
        default: [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0]
      pod:
        $ref: "#/$defs/static_pod"
        default: {}
      grom:
        $ref: "#/$defs/static_grom"
        default: {}
      ml:
        $ref: "#/$defs/static_ml"
        default: {}
      table2:
        $ref: "#/$defs/static_table2"
        default: {}
      comparison:
        $ref: "#/$defs/static_comparison"
        default:
          basis_sizes: [1, 2, 4]
          train_max: 2.5
          ml_architectures: [[16, 2]]
          galerkin: {basis_sizes: [1, 2, 4], sampling: [cells]}

  torn_spheroid:
    description: >-
      Inflation of a torn hollow prolate spheroid, HGO material ([GROM], docs/study.md scene
      torn_spheroid).
    type: object
    additionalProperties: false
    properties:
      methods:
        description: Reduction methods run on this scene (only those that have rules).
        type: array
        uniqueItems: true
        minItems: 1
        items:
          enum: [pod, grom, ml, podml]
        default: [pod, grom, ml, podml]

      geometry:
        type: object
        additionalProperties: false
        default: {}
        properties:
          axial_semi_axis_mm:
            $ref: "#/$defs/positive_number"
            default: 10.0
          equatorial_semi_axis_mm:
            $ref: "#/$defs/positive_number"
            default: 4.5
          wall_thickness_mm:
            $ref: "#/$defs/positive_number"
            default: 0.6
          truncation:
            description: Ends cut at +-truncation * axial semi-axis.
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 0.8
          tear_length_mm:
            $ref: "#/$defs/positive_number"
            default: 5.0
          tear_width_mm:
            description: Hoop width of the tear at mid-span; 0 means an intact wall.
            type: number
            minimum: 0
            default: 1.08

      mesh:
        type: object
        additionalProperties: false
        default: {}
        properties:
          h_mm:
            $ref: "#/$defs/positive_number"
            default: 1.0
          cell_type:
            enum: [hexahedron20, hexahedron27]
            default: hexahedron20
          layers:
            description: Elements through the wall thickness.
            type: integer
            minimum: 1
            default: 1
          intorder:
            description: Quadrature order (4 gives 27 points per hexahedron, like C3D20).
            type: integer
            minimum: 2
            maximum: 8
            default: 4

      material:
        description: Compressible HGO, Abaqus form (docs/study.md); MPa, MPa^-1.
        type: object
        additionalProperties: false
        default: {}
        properties:
          C10_mpa:
            $ref: "#/$defs/positive_number"
            default: 0.006
          k1_mpa:
            $ref: "#/$defs/positive_number"
            default: 15.0
          k2:
            type: number
            minimum: 0
            default: 15.0
          D_per_mpa:
            $ref: "#/$defs/positive_number"
            default: 0.05
          kappa:
            description: Fibre dispersion, 0 (aligned) to 1/3 (isotropic).
            type: number
            minimum: 0
            maximum: 0.3333333333333333
            default: 0.25

      parameter_sets:
        description: >-
          Fibre angles (beta_d, beta_m, beta_p) in degrees, measured from the hoop
          direction, for the distal, mid and proximal thirds.
        type: object
        minProperties: 1
        propertyNames:
          pattern: "^mu[0-9]+$"
        additionalProperties:
          type: array
          minItems: 3
          maxItems: 3
          items:
            type: number
            minimum: 0
            maximum: 90
        default:
          mu1: [35, 35, 55]
          mu2: [35, 35, 65]
          mu3: [25, 25, 65]
          mu4: [35, 25, 55]
          mu5: [25, 35, 55]
          mu6: [35, 25, 65]
          mu7: [25, 35, 65]
          mu8: [25, 25, 55]

      pressures_kpa:
        description: Luminal pressures of the load continuation, strictly increasing.
        type: array
        minItems: 1
        items:
          $ref: "#/$defs/positive_number"
        default: [2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0, 22.5, 25.0,
                  27.5, 30.0, 32.5, 35.0, 37.5, 40.0, 42.5, 45.0, 47.5, 50.0,
                  52.5, 55.0, 57.5, 60.0, 62.5, 65.0, 67.5, 70.0, 72.5, 75.0]

      newton:
        type: object
        additionalProperties: false
        default: {}
        properties:
          rtol:
            description: "Residual norm relative to the external load norm, ||R_free|| / ||f_ext,free||."
            $ref: "#/$defs/positive_number"
            default: 1.0e-10
          max_iterations:
            type: integer
            minimum: 1
            default: 30
          max_bisections:
            description: Load-step halvings allowed when Newton fails.
            type: integer
            minimum: 0
            default: 8
          line_search:
            type: boolean
            default: true

      mesh_convergence:
        description: Paper Fig. 2 - one parameter set at one pressure on a sequence of meshes.
        type: object
        additionalProperties: false
        default: {}
        properties:
          parameter_set:
            type: string
            pattern: "^mu[0-9]+$"
            default: mu1
          pressure_kpa:
            $ref: "#/$defs/positive_number"
            default: 75.0
          h_mm:
            type: array
            minItems: 2
            items:
              $ref: "#/$defs/positive_number"
            default: [2.0, 1.8, 1.6, 1.4, 1.2, 1.0]
      pod:
        $ref: "#/$defs/static_pod"
        default: {}
      grom:
        $ref: "#/$defs/static_grom"
        default: {}
      ml:
        $ref: "#/$defs/static_ml"
        default: {}
      table2:
        $ref: "#/$defs/static_table2"
        default: {}
      comparison:
        $ref: "#/$defs/static_comparison"
        default: {train_max: 50.0}
      nodal_error:
        description: >-
          Paper Fig. 9 - nodal error of G-ROM, ML and POD-ML on the deformed surface, for the
          first parameter set (the paper's mu1) at the given pressures.
        type: object
        additionalProperties: false
        default: {}
        properties:
          pressures_kpa:
            description: Pressures of the snapshots shown; each must be in pressures_kpa.
            type: array
            minItems: 1
            items:
              $ref: "#/$defs/positive_number"
            default: [2.5, 55.0]
          basis_size:
            description: l of the G-ROM and POD-ML shown (paper 11).
            type: integer
            minimum: 1
            default: 11
          ml_architecture:
            description: "[LS, ND] of the ML network shown (paper [128, 2]); one of ml.architectures."
            type: array
            minItems: 2
            maxItems: 2
            items:
              type: integer
              minimum: 1
            default: [128, 2]

  blasting:
    description: >-
      [NIROM] case 2: a borehole of explosive gas in a rock block that fractures (SI units;
      docs/study.md scene blasting). One FOM run per explosive pressure in `runs`.
    type: object
    additionalProperties: false
    properties:
      methods:
        type: array
        uniqueItems: true
        minItems: 1
        items:
          enum: [pod, nirom, prediction]
        default: [pod, nirom, prediction]
      domain:
        description: The gas box (m); the rock block is centred in it.
        type: object
        additionalProperties: false
        default: {}
        properties:
          width:
            $ref: "#/$defs/positive_number"
            default: 3.0
          height:
            $ref: "#/$defs/positive_number"
            default: 3.0
      grid:
        type: object
        additionalProperties: false
        default: {}
        properties:
          nx:
            type: integer
            minimum: 4
            default: 220
          ny:
            type: integer
            minimum: 4
            default: 220
      gas:
        type: object
        additionalProperties: false
        default: {}
        properties:
          gamma:
            type: number
            exclusiveMinimum: 1
            default: 1.4
          gas_constant:
            $ref: "#/$defs/positive_number"
            default: 287.05
          viscosity:
            type: number
            minimum: 0
            default: 0.1
          prandtl:
            $ref: "#/$defs/positive_number"
            default: 0.72
      ambient:
        type: object
        additionalProperties: false
        default: {}
        properties:
          pressure:
            $ref: "#/$defs/positive_number"
            default: 101325.0
          temperature:
            $ref: "#/$defs/positive_number"
            default: 273.15
      borehole:
        type: object
        additionalProperties: false
        default: {}
        properties:
          radius:
            $ref: "#/$defs/positive_number"
            default: 0.2
          temperature:
            $ref: "#/$defs/positive_number"
            default: 1000.0
      runs:
        description: >-
          Run name -> explosive pressure in MPa. `base` is cases 2a/2b (1e9 Pa); the others
          are the parametric family of case 2c.
        type: object
        minProperties: 1
        propertyNames:
          pattern: "^[a-z][a-z0-9_]*$"
        additionalProperties:
          $ref: "#/$defs/positive_number"
        default: {base: 1000.0, train_328: 328.0, train_387: 387.45, train_672: 671.58,
                  train_723: 723.24, test_465: 464.95}
      training_runs:
        description: The runs case 2c trains on (the others are unseen).
        type: array
        items:
          type: string
        default: [train_328, train_387, train_672, train_723]
      test_runs:
        description: The unseen runs of case 2c.
        type: array
        items:
          type: string
        default: [test_465]
      figure_run:
        description: The run whose fields the FOM figure shows (cases 2a/2b by default).
        type: string
        default: base
      boundaries:
        type: object
        additionalProperties: false
        default: {}
        properties:
          left:
            $ref: "#/$defs/boundary_kind"
            default: open
          right:
            $ref: "#/$defs/boundary_kind"
            default: open
          bottom:
            $ref: "#/$defs/boundary_kind"
            default: open
          top:
            $ref: "#/$defs/boundary_kind"
            default: open
      rock:
        description: The block, an O-grid of n_around x n_radial x 2 triangles around the borehole.
        type: object
        additionalProperties: false
        default: {}
        properties:
          half_width:
            $ref: "#/$defs/positive_number"
            default: 1.0
          n_around:
            type: integer
            minimum: 8
            multipleOf: 4
            default: 180
          n_radial:
            type: integer
            minimum: 1
            default: 45
          density:
            $ref: "#/$defs/positive_number"
            default: 2340.0
          youngs_modulus:
            $ref: "#/$defs/positive_number"
            default: 2.65e+10
          poisson_ratio:
            type: number
            minimum: 0
            exclusiveMaximum: 0.5
            default: 0.25
          damping_ratio:
            description: >-
              Viscous element damping as a fraction of critical (Munjiza 2004, sec. 4.4:
              eta = 2 xi h sqrt(E rho); rombench.fom.fdem.damping_forces). Ours: the papers
              give none; 0 keeps the elements elastic.
            type: number
            minimum: 0
            maximum: 1
            default: 0.0
          damping_length:
            description: >-
              Element size (m) at which damping_ratio is the fraction of critical: one
              viscosity eta = 2 xi L sqrt(E rho) for every element, the same on any mesh.
              null (default): each element's own size (Munjiza's form; the damping of a
              given wavelength then falls as the mesh is refined).
            type: [number, "null"]
            exclusiveMinimum: 0
            default: null
          contact:
            description: >-
              Penalty contact between fragments (node in triangle; rombench.fom.fdem.contact_forces).
            type: boolean
            default: true
          fracture:
            type: boolean
            default: true
          held_outer_edge:
            description: >-
              Hold the block's outer edge (ours: it stands for the surrounding rock mass;
              free, the 1 GPa borehole throws the shattered block out of the gas box).
            type: boolean
            default: true
          joints:
            $ref: "#/$defs/joint_law"
            default: {penalty: 2.0e+10, tensile_strength: 4.0e+6, cohesion: 1.4e+7,
                      friction_angle_deg: 30.0, fracture_energy: 20.0, softening: calibrated}
      coupling:
        type: object
        additionalProperties: false
        default: {}
        properties:
          relaxation_time:
            description: >-
              Brinkman eta (s), about 5 gas steps; 1e-6 s inverts the borehole's triangles
              (the exchange of part-covered cells lands on few nodes), and with the seal
              1e-5 s (under one gas step) lets the gas trapped against the sealed faces
              throw the held block into an oscillation (docs/results.md).
            $ref: "#/$defs/positive_number"
            default: 1.0e-4
          samples:
            type: integer
            minimum: 1
            default: 3
          seal:
            description: >-
              Make the faces between fully covered cells impermeable (see immersed_wall):
              the intact rock keeps the borehole gas out (docs/results.md); cracks that
              open uncover cells and let it in.
            type: boolean
            default: true
          margin:
            description: >-
              Coverage tolerance in sample spacings: a sample this close to a triangle is
              in it, so joints open to the gas only beyond twice that gap.
            type: number
            minimum: 0
            maximum: 0.5
            default: 0.25
          crack_pressure:
            description: >-
              The gas pressure over the ambient one as a traction on both faces of every
              broken joint open to the gas (see immersed_wall): the gas that enters a crack
              pushes its faces apart, as it drives radial cracks in blasting.
            type: boolean
            default: true
          solid_safety:
            description: >-
              Solid step as a fraction of the solid's explicit limit (fdem.stable_time_step),
              one size for the whole run (see immersed_wall). The element damping sets the
              limit of the rock near the borehole. Within it the penalty contact's error
              grows as the step squared: the paper-size 1 GPa run loses 0.27 % of its energy
              by 1.6 ms at 0.4 and 1.19 % at 0.8, hence 0.4 here (the paper's size, and
              smoke.yaml's coarser block, whose 723 MPa run inverts a triangle at 0.8);
              config/config.yaml's reduced block steps at 0.8, where its six 0.2 s runs and
              the fracture benchmark's variants close their budgets (docs/results.md). (A fixed 0.4 of the
              h_min / c estimate used before was 1.01 of this limit on the reduced rock and
              1.23 on a rock refined twice, whose triangles then blew apart within 0.1 ms.)
            default: 0.4
      scheme:
        $ref: "#/$defs/flow_scheme"
        default: {}
      budget:
        $ref: "#/$defs/energy_budget"
        default: {}
      time:
        type: object
        additionalProperties: false
        default: {}
        properties:
          t_end:
            $ref: "#/$defs/positive_number"
            default: 0.2
          output_interval:
            $ref: "#/$defs/positive_number"
            default: 8.0e-4
      nirom:
        $ref: "#/$defs/nirom_section"
        default:
          cases:
            2a: {centering: mean, modes: [100]}
            2b: {centering: nomean, modes: [6, 12, 50]}
            2c: {centering: nomean, modes: [24], train: [train_328, train_387, train_672, train_723],
                 predict: test_465, figure_times: [0.12]}
          probe: [1.5, 1.6333]
          pod_cost: {modes: [6, 12, 50]}
      prediction:
        $ref: "#/$defs/fluid_prediction"
        default: {}
      figure_times:
        type: array
        minItems: 1
        items:
          type: number
          minimum: 0
        default: [0.04, 0.16]
