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
      - dask==2026.11.0  # normlab sweep / --scheduler (the cluster extra; same pins as requirements.txt)
      - distributed==2026.11.0
      - -e .
