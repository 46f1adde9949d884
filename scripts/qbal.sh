#!/usr/bin/env bash
# One entry point for setting up, building and checking qbal on Debian 12 (as root, or with sudo).
#   bash scripts/qbal.sh run    install what is missing, build Release, run the main job
#   bash scripts/qbal.sh test   install what is missing, build, run the whole suite (Release with
#                               warnings as errors, the Python package, 60 s of each fuzz target,
#                               then again under ASan + UBSan)
# Idempotent: packages already present are not reinstalled, builds are incremental.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

# Debian packages, each for a reason (README.md, "Dependencies").
packages=(
  build-essential cmake ninja-build pkg-config ccache
  libnlopt-cxx-dev coinor-libipopt-dev libeigen3-dev libfmt-dev libcli11-dev libtomlplusplus-dev
  nlohmann-json3-dev libboost-dev libgtest-dev libbenchmark-dev gnuplot-nox chromium
  coinor-libclp-dev clang-16 libclang-rt-16-dev libopenmpi-dev openmpi-bin strace
  pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest python3-matplotlib
  python3-setuptools python3-wheel python3-build python3-venv jupyter-nbconvert python3-ipykernel
)

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

install_missing() {
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "qbal setup: all ${#packages[@]} packages present"
    return
  fi
  echo "qbal setup: installing ${missing[*]}"
  as_root env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {  # $1: preset
  local launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake --preset "$1" "${launcher[@]}" >/dev/null
  cmake --build --preset "$1"
}

# `import qbal` for Debian's python3 after `run`: a .pth file in the user's site-packages names the
# release build's python/ directory (docs/python.md). In a venv, `pip install --no-build-isolation .`.
link_python_package() {
  local site
  site=$(/usr/bin/python3 -m site --user-site)
  mkdir -p "$site"
  echo "$here/build/release/python" >"$site/qbal-build.pth"
}

main_job() {  # the least peak of the switched charge that holds the node and the perigee of the bundled LEO problem
  ./build/release/qbal optimize problems/leo_hold_node_perigee.toml
}

case "${1:-}" in
  run)
    install_missing
    build release
    link_python_package
    main_job
    ;;
  test)
    install_missing
    build ci
    ctest --preset ci
    bash tests/python/run.sh build/ci
    bash scripts/fuzz.sh --seconds 60
    build asan
    ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --preset asan
    ;;
  *)
    echo "usage: bash scripts/qbal.sh run|test" >&2
    exit 2
    ;;
esac
