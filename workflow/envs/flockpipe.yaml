# Software environment of every rule (for `--use-conda`; these machines run without conda and
# use the pip-installed package instead: `pip install -e .`).
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip=24.2
  - numpy=2.1.3
  - scipy=1.15.2
  - scikit-learn=1.5.2
  - pandas=2.2.3
  - pyarrow=18.1.0
  - numba=0.60.0
  - matplotlib=3.9.2
  - pyyaml=6.0.2
  - pip:
      - mujoco==3.2.6
      - -e ../..
