# Snakemake workflow profile for a SLURM cluster, for snakemake 9.27.1 with
# snakemake-executor-plugin-slurm 2.8.0 (pins: requirements-slurm.txt):
#   pip install -r requirements-slurm.txt
#   snakemake --workflow-profile workflow/profiles/slurm                  # paper study
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/smoke.yaml
# On the one-node test cluster of .ci/slurm/ (no slurmdbd, so no sacct) add
#   --slurm-status-command squeue        (see .ci/slurm/run_smoke_on_slurm.sh).
#
# What the plugin makes of a job's resources (sbatch options):
#   runtime        -> -t MINUTES         (an integer is minutes)
#   mem_mb         -> --mem MB           (per job, i.e. per node: every job is 1 task)
#   cpus_per_task  -> --cpus-per-task N  (when unset the plugin takes the rule's threads;
#                     set explicitly below, equal to each rule's `threads:`, which is 1 for
#                     every rule; a rule without `threads:` has 1)
#   slurm_partition-> -p NAME            (unset: the cluster's default partition, the one
#                     `sinfo` marks with *)
#   slurm_account  -> -A NAME            (unset: the plugin guesses it from sacct, or
#                     submits without one; the plugin validates a given account with
#                     sacctmgr/sshare, which needs slurmdbd)
# A cluster that needs a partition or an account: add slurm_partition / slurm_account to
# default-resources below. Note that `--default-resources ...` on the command line
# REPLACES this whole default-resources block (profile keys are merged only at the top
# level), so repeat runtime, mem_mb and cpus_per_task there too.
executor: slurm
jobs: 100                     # jobs in the queue at once
latency-wait: 60              # shared file systems lag: seconds to wait for an output file
retries: 1                    # one resubmission of a failed job (node trouble, preemption;
                              # a blasting run resumes from its checkpoint, docs/design.md)
rerun-incomplete: true

# Rules not listed under set-resources (e.g. the target rule `all`, which runs no job).
# No cpus_per_task here: for a rule not listed below the plugin then passes the rule's
# threads, whatever they are (a default of 1 would starve a rule with `threads: 4`).
default-resources:
  runtime: 30                 # minutes
  mem_mb: 2000

# Every rule of workflow/rules/*.smk: the one place where a job's requests are set (the
# rules declare threads only). runtime in minutes, mem_mb in MB. "measured" is the largest elapsed time and
# max RSS over the committed benchmark files (results/paper/benchmarks, paper study, one
# core each); the requests leave a wide margin over them.
# Networks on GPUs: ml_fold, podml_fold, ml_split_fold and podml_split_fold train on a GPU
# with the overlay config/gpu.yaml (ml.device: cuda) given after the study's config,
#   --configfile config/config.yaml config/gpu.yaml
# and their `# gpu: 1` lines below uncommented: the plugin then submits them with
# --gpus=1 (add gpu_model: NAME for --gpus=NAME:1, or write gres: "gpu:1" for
# --gres=gpu:1 instead, never both), and slurm_partition: NAME where the GPUs have a
# partition of their own. Their runtimes below are CPU measurements, an upper bound; the
# GPU path is tested for equality on the CPU only so far (docs/results.md, "Measured
# performance"), so no GPU time is quoted here.
set-resources:
  # --- torn_spheroid FOM (workflow/rules/fom.smk) ---
  fom_torn_spheroid_run:      # threads 1; measured 157 s, 790 MB
    runtime: 60
    mem_mb: 2000
    cpus_per_task: 1
  fom_torn_spheroid_gather:   # threads 1; reads/writes the snapshot files
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  fom_spring_chain:           # threads 1; the toy scene (workflow/rules/spring_chain.smk), seconds
    runtime: 10
    mem_mb: 1000
    cpus_per_task: 1
  mesh_convergence_run:       # threads 1; measured 72 s, 573 MB
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  mesh_convergence_gather:    # threads (none) = 1; a CSV and a figure
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  # --- G-ROM / ML / POD-ML on every static scene (workflow/rules/grom.smk; measured: torn_spheroid) ---
  pod_displacement:           # threads 1; measured 3 s, 339 MB
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  grom:                       # threads 1; measured 111 s, 904 MB
    runtime: 60
    mem_mb: 4000
    cpus_per_task: 1
  ml_fold:                    # threads 1; measured 916 s, 1179 MB
    runtime: 120
    mem_mb: 4000
    cpus_per_task: 1
    # gpu: 1                  # the GPU variant: see 'Networks on GPUs' above
  podml_fold:                 # threads 1; measured 117 s, 675 MB
    runtime: 60
    mem_mb: 4000
    cpus_per_task: 1
    # gpu: 1                  # the GPU variant: see 'Networks on GPUs' above
  ml_gather:                  # threads (none) = 1
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  report_torn_spheroid:       # threads (none) = 1; figures and tables
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  report_spring_chain:        # threads (none) = 1; figures and tables (config/toy.yaml)
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  comparison_baselines:       # threads 1; measured 1743 s CPU (kfold), 1888 s, 94 s, with
                              # the inner selection (docs/results.md)
    runtime: 60
    mem_mb: 4000
    cpus_per_task: 1
  comparison_networks:        # threads 1; reads a split's network fold files: seconds
    runtime: 15
    mem_mb: 2000
    cpus_per_task: 1
  comparison_galerkin:        # threads 1; measured (paper size, 2026-12-18): one set out
    runtime: 120              # about 7 min and 1 GB per fold; pressure extrapolation and a
    mem_mb: 6000              # kfold fold solve all 8 sets' paths: about 35 min
    cpus_per_task: 1
  ml_split_fold:              # threads 1; measured 73 s, 817 MB (paper recipe), 643 s
    runtime: 240              # (converged, 128x2; its 5.5 GB was a leak, fixed: docs/results.md);
                              # converged 2048x2: about 1.9 h estimated
    mem_mb: 4000
    cpus_per_task: 1
    # gpu: 1                  # the GPU variant: see 'Networks on GPUs' above
  podml_split_fold:           # threads 1; measured 135 s (paper recipe), 129 s, 1849 MB (converged)
    runtime: 60
    mem_mb: 4000
    cpus_per_task: 1
    # gpu: 1                  # the GPU variant: see 'Networks on GPUs' above
  comparison_torn_spheroid:   # threads (none) = 1; tables and figures
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  comparison_spring_chain:    # threads (none) = 1; tables and figures (config/toy.yaml)
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  nodal_error_torn_spheroid:  # threads (none) = 1; VTU files of Fig. 9
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  figure_nodal_error:         # threads (none) = 1; one figure
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  # --- fluid-solid scenes (workflow/rules/fluid.smk) ---
  fom_immersed_wall:          # threads 1; measured 11 s, 999 MB
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  figure_immersed_wall_fields:  # threads (none) = 1; one figure
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  fom_immersed_wall_family_run:  # threads 1; measured 10-16 s, 480 MB (paper size)
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  gather_immersed_wall_family:  # threads (none) = 1; the 7 runs in memory (1.7 GB of fields)
    runtime: 30
    mem_mb: 8000
    cpus_per_task: 1
  fom_blasting_run:           # threads 1; measured 810 s, 457 MB
    runtime: 600
    mem_mb: 6000
    cpus_per_task: 1
  gather_blasting:            # threads (none) = 1; all runs in memory
    runtime: 30
    mem_mb: 8000
    cpus_per_task: 1
  figure_blasting_fields:     # threads (none) = 1; one figure
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  # --- NIROM (workflow/rules/nirom.smk), one rule of each kind per fluid scene ---
  nirom_pod_immersed_wall:    # threads 1; measured 8 s, 654 MB
    runtime: 30
    mem_mb: 8000
    cpus_per_task: 1
  nirom_pod_blasting:         # threads 1; measured 7 s, 748 MB
    runtime: 30
    mem_mb: 8000
    cpus_per_task: 1
  nirom_case_immersed_wall:   # threads 1; measured 8 s, 928 MB
    runtime: 30
    mem_mb: 12000
    cpus_per_task: 1
  nirom_case_blasting:        # threads 1; measured 12 s, 1295 MB
    runtime: 30
    mem_mb: 12000
    cpus_per_task: 1
  report_nirom_immersed_wall: # threads (none) = 1; figures and tables
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  report_nirom_blasting:      # threads (none) = 1; figures and tables
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  prediction_fold:            # threads 1; measured (paper size, immersed_wall, 2026-12-22):
    runtime: 120              # 21 min of CPU and 2.5 GB per fold with pod_ml (its 8 networks
                              # 112 to 158 s each), 5 min without
    mem_mb: 6000
    cpus_per_task: 1
  prediction_immersed_wall:   # threads (none) = 1; tables and figures
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  prediction_blasting:        # threads (none) = 1; tables and figures
    runtime: 30
    mem_mb: 2000
    cpus_per_task: 1
  # --- stability study (workflow/rules/stability.smk) ---
  stability_measure:          # threads 1; one job per family
    runtime: 120
    mem_mb: 4000
    cpus_per_task: 1
  stability:                  # threads (none) = 1; the verdict table and
    runtime: 30               # figures from the families' measurements
    mem_mb: 2000
    cpus_per_task: 1
  # --- study-wide products (workflow/rules/report.smk) ---
  summary:                    # threads (none) = 1; concatenates markdown
    runtime: 10
    mem_mb: 1000
    cpus_per_task: 1
  headline:                   # threads (none) = 1; a table and a figure from metrics.csv
    runtime: 10
    mem_mb: 1000
    cpus_per_task: 1
  decision:                   # threads (none) = 1; a table and a figure from the selected tables
    runtime: 10
    mem_mb: 1000
    cpus_per_task: 1
  stage_times:                # threads (none) = 1; a table of the benchmarks
    runtime: 10
    mem_mb: 1000
    cpus_per_task: 1
  provenance:                 # threads (none) = 1; a table of the provenance records
    runtime: 10
    mem_mb: 1000
    cpus_per_task: 1
# Not here: `all` (no job) and `figures` (localrule: runs where snakemake runs).
