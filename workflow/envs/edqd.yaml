# Software environment of every rule, used only under `snakemake --sdm conda` (the default runs the rules in
# the environment Snakemake itself runs in: .venv, installed from environment.lock). It mirrors the direct
# dependencies of requirements.in at the versions pinned in environment.lock (from PyPI, as the lock is).
# The rules call the `edqd` command, so install the package into the environment once it is created
# (Snakemake copies this file, so a relative path to the package cannot be given here):
#   snakemake --sdm conda --conda-create-envs-only --config preset=smoke
#   conda run -p .snakemake/conda/<hash> python -m pip install --no-deps -e .
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip
  - pip:
      - numpy==2.4.6
      - numba==0.68.1
      - llvmlite==0.50.0
      - pandas==3.1.2
      - scipy==1.17.1
      - statsmodels==0.15.0
      - pingouin==0.7.0
      - matplotlib==3.11.2
      - pyyaml==6.0.4
