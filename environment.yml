# conda users: conda env create -f environment.yml && conda activate normlab
name: normlab
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r requirements.txt
      - statsmodels==0.15.0  # normlab study's regressions (the same pin as requirements.txt)
      - -e .
