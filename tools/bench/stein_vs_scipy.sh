#!/usr/bin/env bash
# Stabilis' shifted Stein solver against scipy and GNU Octave/SLICOT on the same matrices.
#   tools/bench/stein_vs_scipy.sh [--with-octave] [BUILD_DIR] [-- extra args of stein_vs_scipy.py]
# Installs Debian's python3-scipy (and with --with-octave: octave, octave-control) through apt-get
# when missing and run as root. Builds nothing: BUILD_DIR (default build) must hold bin/bench_stein.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
with_octave=0
build="build"
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --with-octave) with_octave=1 ;;
    --) shift; extra=("$@"); break ;;
    *) build="$1" ;;
  esac
  shift
done

need=()
/usr/bin/python3 -c 'import scipy' 2>/dev/null || need+=(python3-scipy)
if [ "$with_octave" = 1 ]; then
  command -v octave >/dev/null || need+=(octave)
  dpkg-query -W -f='${Status}' octave-control 2>/dev/null | grep -q "install ok installed" || need+=(octave-control)
fi
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "stein_vs_scipy: missing ${need[*]}; run as root or install them" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${need[@]}"
fi
octave_flag=()
[ "$with_octave" = 1 ] || command -v octave >/dev/null || octave_flag=(--no-octave)
exec /usr/bin/python3 "$here/stein_vs_scipy.py" --build "$build" "${octave_flag[@]}" "${extra[@]}"
