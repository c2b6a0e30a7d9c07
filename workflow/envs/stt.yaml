# Software for every rule, for `snakemake --software-deployment-method conda`.
# The default deployment is the project's .venv (make artifacts), pinned by
# constraints.txt; this environment installs the same pins. Paths are relative to
# this file.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - --constraint ../../constraints.txt
      - --editable ../..
