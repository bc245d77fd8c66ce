# A conda environment for quicksand off Debian (docs/install.md), from conda-forge
# and bioconda (snakemake). UNTESTED: CI tests Debian 12's packages, whose
# versions are the minimums below. Use it from the repository root:
#   conda env create -f environment.yml && conda activate quicksand
#   cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j2
#   pip install --no-build-isolation --no-deps -e analysis
#   snakemake -j2 --configfile config/ci.yaml
name: quicksand
channels:
  - conda-forge
  - bioconda
dependencies:
  # the engine
  - cmake >=3.25
  - cxx-compiler          # gcc 12 or later on Linux (tested: Debian's gcc 12)
  - make
  - eigen >=3.4
  - hdf5 >=1.10.8
  - nlohmann_json >=3.11
  - gtest >=1.12          # the C++ tests
  # the workflow and the analysis
  - python >=3.11
  - numpy >=1.24
  - pandas >=1.5
  - h5py >=3.7
  - matplotlib-base >=3.6
  - pyyaml >=6.0
  - jsonschema >=4.10
  - snakemake-minimal >=7.21,<8   # the workflow uses Snakemake 7's interface
  - pytest >=7.2
  - pip
  - setuptools >=61
  - wheel
