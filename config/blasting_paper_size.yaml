# The blasting scene of [NIROM] case 2 at the paper's size (220 x 220 cells, 16200 rock
# triangles: the schema's defaults), alone. A run takes many hours on one core (docs/results.md,
# "Measured performance"), which is why config/config.yaml runs the block reduced; each run
# saves a checkpoint every 10 minutes and a rerun continues from it. On a cluster:
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/blasting_paper_size.yaml
study: blasting_paper_size
scenes:
  blasting: {}
stability: {enabled: false}
