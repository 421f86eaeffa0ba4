# Shared by lyap_vs_scipy.sh and stein_vs_scipy.sh; sourced, not run.
# run_vs_scipy NAME ARGS...: parses [--with-octave] [BUILD_DIR] [-- extra args of NAME.py], installs
# Debian's python3-scipy (and with --with-octave: octave, octave-control) through apt-get when missing
# and run as root, and runs tools/bench/NAME.py on BUILD_DIR (default build) with Debian's python3.
run_vs_scipy() {
  local name="$1"
  shift
  local dir with_octave=0 build="build"
  dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
  local extra=()
  while [ $# -gt 0 ]; do
    case "$1" in
      --with-octave) with_octave=1 ;;
      --) shift; extra=("$@"); break ;;
      *) build="$1" ;;
    esac
    shift
  done
  local need=()
  /usr/bin/python3 -c 'import scipy' 2>/dev/null || need+=(python3-scipy)
  if [ "$with_octave" = 1 ]; then
    command -v octave >/dev/null || need+=(octave)
    dpkg-query -W -f='${Status}' octave-control 2>/dev/null | grep -q "install ok installed" || need+=(octave-control)
  fi
  if [ ${#need[@]} -gt 0 ]; then
    if [ "$(id -u)" -ne 0 ]; then
      echo "$name: missing ${need[*]}; run as root or install them" >&2
      exit 1
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${need[@]}"
  fi
  local octave_flag=()
  [ "$with_octave" = 1 ] || command -v octave >/dev/null || octave_flag=(--no-octave)
  exec /usr/bin/python3 "$dir/$name.py" --build "$build" "${octave_flag[@]}" "${extra[@]}"
}
