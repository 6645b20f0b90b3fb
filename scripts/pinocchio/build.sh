#!/usr/bin/env bash
# scripts/pinocchio/build.sh [native] [generic] -- builds nullspace's Pinocchio driver
# (scripts/pinocchio/driver.cpp) into $BENCH_HOME/build/pin_driver_<variant>.
#
# Pinocchio is the PyPI wheel `pin` 4.1.0, used header-only (every algorithm template is
# instantiated in driver.cpp with the variant's flags; only the URDF parser comes from the
# wheel's libpinocchio_parsers). If $BENCH_HOME/venv (or $PINOCCHIO_VENV) has no python, a
# venv is created there with pin, example-robot-data (the URDFs compare-pinocchio.sh uses),
# and the header-only Eigen and urdfdom headers.
#
# Variants (default: both, one after the other: each takes several minutes and ~6 GB):
#   native   g++ -O3 -march=native (the ABI macros below keep Eigen's layout the wheel's)
#   generic  g++ -O3, baseline x86-64 (SSE2)
# A variant is rebuilt only when driver.cpp or its flags changed (stamp file beside it).
#
# Environment: BENCH_HOME [~/.cache/nullspace-pinocchio-bench], PINOCCHIO_VENV
# [$BENCH_HOME/venv], CXX [g++]; PIN_DRIVER_STALE_OK=1: keep an existing binary built from
# another driver.cpp or other flags (say so, do not rebuild).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
BENCH_HOME="${BENCH_HOME:-${XDG_CACHE_HOME:-$HOME/.cache}/nullspace-pinocchio-bench}"
VENV="${PINOCCHIO_VENV:-$BENCH_HOME/venv}"
CXX="${CXX:-g++}"
VARIANTS=("$@")
[ "${#VARIANTS[@]}" -gt 0 ] || VARIANTS=(native generic)

mkdir -p "$BENCH_HOME/build"
if [ ! -x "$VENV/bin/python" ]; then
  echo "# creating $VENV with pin 4.1.0 and example-robot-data 6.0.0" >&2
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q "pin==4.1.0" "example-robot-data==6.0.0" "cmeel-eigen==3.4.1" \
    "cmeel-urdfdom-headers==3.0.0" >&2
fi
SITE="$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
P="$SITE/cmeel.prefix"
[ -d "$P/include/pinocchio" ] || { echo "no Pinocchio headers under $P" >&2; exit 1; }
if [ ! -f "$P/include/eigen3/Eigen/Core" ] || [ ! -f "$P/include/urdfdom_headers/urdf_model/model.h" ]; then
  "$VENV/bin/pip" install -q "cmeel-eigen==3.4.1" "cmeel-urdfdom-headers==3.0.0" >&2
fi

# The definitions the wheel's CMake targets carry (pinocchio::pinocchio_headers/parsers).
# -fopenmp is for the ModelPool (--batch); EIGEN_DONT_PARALLELIZE keeps Eigen's own products
# single-threaded (with OpenMP on, Eigen splits large products over threads on its own: that
# would time more than one core, and it crashed on 49x49 products with the ABI macros below).
COMMON="-std=c++17 -O3 -DNDEBUG -fopenmp -DEIGEN_DONT_PARALLELIZE \
 -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
 -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 \
 -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0 \
 -DPINOCCHIO_DISABLE_UNSUPPORTED_WARNINGS"
INCS="-I$P/include -I$P/include/pinocchio/deprecated -I$P/include/eigen3 -I$P/include/urdfdom_headers"
LIBS="-L$P/lib -lpinocchio_parsers -lpinocchio_default -Wl,-rpath,$P/lib"

flags_of() {
  case "$1" in
    # EIGEN_MAX_ALIGN_BYTES=16 and EIGEN_MALLOC_ALREADY_ALIGNED=1 keep Eigen's struct layout
    # and allocator those of the SSE2-built wheel, whose parser builds the Model (without
    # them, freeing a wheel-allocated Model crashes).
    native) echo "$COMMON -march=native -DEIGEN_MAX_ALIGN_BYTES=16 -DEIGEN_MALLOC_ALREADY_ALIGNED=1" ;;
    generic) echo "$COMMON" ;;
    *) echo "unknown variant '$1' (native, generic)" >&2; exit 2 ;;
  esac
}

for v in "${VARIANTS[@]}"; do
  flags="$(flags_of "$v" | tr -s ' ')"
  bin="$BENCH_HOME/build/pin_driver_$v"
  want="$CXX $flags | $(cksum < "$HERE/driver.cpp")"
  if [ -x "$bin" ] && [ "$(cat "$bin.flags" 2>/dev/null)" = "$want" ]; then
    echo "# $bin is up to date" >&2
    continue
  fi
  if [ -x "$bin" ] && [ "${PIN_DRIVER_STALE_OK:-0}" = 1 ]; then
    echo "# WARNING: $bin is stale (built from another driver.cpp or flags); kept (PIN_DRIVER_STALE_OK=1)" >&2
    continue
  fi
  echo "# building $bin ($v; several minutes) ..." >&2
  # shellcheck disable=SC2086
  "$CXX" $flags -DDRIVER_FLAGS="\"$(echo "$flags" | sed 's/"//g')\"" $INCS "$HERE/driver.cpp" \
    -o "$bin.tmp" $LIBS
  mv "$bin.tmp" "$bin"
  echo "$want" > "$bin.flags"
done
