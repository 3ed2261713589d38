# The toy study of docs/extending.md: the spring chain (rombench.fom.scenes.spring_chain,
# closed-form FOM) alone, through every [GROM] method rule of the workflow (about a minute):
#   snakemake --configfile config/toy.yaml --cores 2
# The networks are small and trained fast (the problem is linear). tests/test_spring_chain.py
# runs this file.
study: toy
scenes:
  spring_chain:
    parameter_sets: {s1: [0.0, 0.0], s2: [1.0, 0.0], s3: [0.0, 2.0], s4: [-0.5, 1.0],
                     s5: [2.0, -1.0], s6: [0.5, 0.5]}
    grom: {max_basis: 6, timing_snapshots: 1, timing_repeats: 1}
    ml: {architectures: [[16, 2]], podml_architecture: [16, 2], podml_max_basis: 4,
         epochs: 400, learning_rate: 0.01, folds: 3,
         converged: {epochs: 3000, patience: 300}}
    comparison: {basis_sizes: [1, 2, 4], train_max: 2.5, ml_architectures: [[16, 2]],
                 methods: [pod_rbf, pod_gpr, pod_load, pod_nearest],
                 galerkin: {basis_sizes: [1, 2, 4], taus: [1.0e-2, 1.0e-4], sampling: [cells]},
                 # the chain's end load is the same vector for every set: Psi^T f cannot
                 # tell the sets apart, so POD-load interpolates nothing; smoothing averages
                 pod_load: {smoothing: 1.0e-3}}
stability: {enabled: false}
