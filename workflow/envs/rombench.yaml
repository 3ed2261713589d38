# The software of every rule, for `snakemake --use-conda`. The default run (and CI) uses
# the current Python instead, installed from environment.txt; these are the same pins,
# and tests/test_workflow.py checks that the two lists agree. conda runs pip from this
# file's folder, so the project itself is ../.. (not tried here: no conda on the CI image).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - numpy==2.4.6
      - scipy==1.17.1
      - scikit-fem==12.0.2
      - scikit-learn==1.9.1
      - h5py==3.16.0
      - pandas==3.1.2
      - matplotlib==3.11.2
      - tqdm==4.70.1
      - threadpoolctl==3.8.0
      - pyyaml==6.0.3
      - jsonschema==4.26.0
      - meshio==5.3.5
      - numba==0.68.1
      - torch==2.13.0
      - snakemake==9.27.1
      - pytest==9.0.3
      - pytest-xdist==3.8.0
      - ruff==0.17.7
      - -e ../..
