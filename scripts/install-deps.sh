#!/usr/bin/env bash
# Installs every Debian 12 package that vsaopt's build, tests, benchmarks and figures need.
# Idempotent: apt-get skips what is already there. Run as root (or through sudo).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git clang-format
  # numerics (DESIGN.md, "Dependencies")
  libeigen3-dev          # linear algebra, matrix exponential (unsupported/MatrixFunctions)
  libboost-dev           # Boost.Math root finding, Boost.Odeint Runge-Kutta (header-only)
  libsundials-dev        # CVODES: adaptive integration with root finding and quadratures
  libnlopt-cxx-dev       # NLopt: Nelder-Mead and SLSQP for switching-time optimization
  coinor-libipopt-dev    # IPOPT (with MUMPS): the sparse NLP solver of direct collocation
  libtbb-dev             # parallel sweeps
  libopenmpi-dev openmpi-bin  # mpirun -n N vsaopt sweep|design (issue 18; the CLI only)
  liburdfdom-dev         # URDF robots (issue 16)
  liborocos-kdl-dev      # chain dynamics: the tests' independent oracle
  # input/output and the command line
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  gnuplot-nox            # figures
  python3-scipy          # the side-by-side baseline in bench/baseline (SciPy, as researchers use)
  # the Python bindings (python/, docs/python.md): the module, its tests, the plotted example
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest python3-matplotlib
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev librapidcheck-dev
  clang libclang-rt-14-dev  # libFuzzer (scripts/run-fuzz.sh)
)

export DEBIAN_FRONTEND=noninteractive
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${packages[@]}"
