# Snakemake workflow profile for a SLURM cluster:
#   pip install snakemake-executor-plugin-slurm
#   snakemake --workflow-profile workflow/profiles/slurm
# Each rule's `threads:` is its cpus_per_task; runtime (minutes) and mem_mb are set per rule
# in workflow/rules/*.smk and can be overridden below.
executor: slurm
jobs: 100                     # jobs in the queue at once
latency-wait: 60              # shared file systems lag
retries: 1
rerun-incomplete: true
default-resources:
  runtime: 30                 # minutes
  mem_mb: 2000
  cpus_per_task: 1
set-resources:
  fom_torn_spheroid_run:      # one parameter set at h = 1 mm: ~70 s CPU, < 1 GB
    runtime: 30
    mem_mb: 3000
  mesh_convergence_run:
    runtime: 30
    mem_mb: 3000
