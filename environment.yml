# conda users: conda env create -f environment.yml && conda activate normlab
name: normlab
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r requirements.txt
      - -e .
