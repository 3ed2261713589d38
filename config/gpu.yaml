# An overlay, not a study: the networks of torn_spheroid (Table 2's and the comparison's)
# train on a GPU. Give it after the study's config; Snakemake merges the files in order:
#   snakemake --workflow-profile workflow/profiles/slurm \
#     --configfile config/config.yaml config/gpu.yaml
# and uncomment the GPU lines of workflow/profiles/slurm/config.yaml (the network rules).
# cuda is refused, naming ml.device, on a machine where torch sees no GPU; auto takes one
# where present. The networks predict on the CPU either way (online times stay CPU times).
scenes:
  torn_spheroid:
    ml:
      device: cuda
