# Conda environment of trackdeg: `conda env create -f environment.yml`, then `conda activate trackdeg`.
# It installs the package from this clone with the book's tools and JupyterLab (pip, from PyPI).
# Binder builds its image from this file too.
name: trackdeg
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e .[book,lab]
