#!/usr/bin/env bash
# Installs PySPH 1.0b2, the peer `cargo xtask bench-rings` runs back to back with Ricochet
# (docs/perf/rings-vs-pysph.md), into peers/pysph-venv below the folder it is run from.
# Provenance: the recipe this project's benchmarking used on its Debian 12 machines (Python
# 3.11, gcc 12.2), kept here so the repository needs nothing beside it. PySPH is an sdist only:
# pip builds it (about 4 min on 2 cores) with Cython 3 and numpy 2 in its isolated build env.
set -eu
mkdir -p peers
python3 -m venv peers/pysph-venv
# shellcheck disable=SC1091
source peers/pysph-venv/bin/activate
pip install -U pip setuptools wheel
pip install --pre pysph==1.0b2
# numpy 2.4 turns `"%g" % one_element_array` into a TypeError, which kills
# solid_mech/rings.py at start-up; numpy 2.3.5 only warns.
pip install numpy==2.3.5
# With h5py present PySPH writes .hdf5 instead of .npz: keep it out.
pip uninstall -y h5py || true
python -c "import pysph, numpy; print('pysph', pysph.__version__, 'numpy', numpy.__version__)"
