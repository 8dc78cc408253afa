#!/usr/bin/env bash
# Installs the Debian packages tidewatch needs, if any is missing.
# As root it runs apt-get; otherwise it prints the exact command to run and fails.
#   scripts/install-deps.sh                 what `make`, `make test` and `make demo` need
#   scripts/install-deps.sh --with-pcl      also PCL (make pcl-bench)
#   scripts/install-deps.sh --with-browser  also Chromium (the demo page's headless check in make test)
set -euo pipefail
packages=(build-essential cmake pkg-config
          libopencv-dev libopencv-contrib-dev libeigen3-dev nlohmann-json3-dev libcli11-dev
          libyaml-cpp-dev libmatio-dev zlib1g-dev libgtest-dev libgmock-dev libbenchmark-dev)
for option in "$@"; do
  case "$option" in
    --with-pcl) packages+=(libpcl-dev) ;;
    --with-browser) packages+=(chromium) ;;
    # The fuzz targets (make fuzz) need clang with libFuzzer and the sanitizer runtimes.
    --with-fuzz) packages+=(clang-14 libfuzzer-14-dev libclang-rt-14-dev) ;;
    *) echo "install-deps: unknown option $option" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
cmd="apt-get install -y --no-install-recommends ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "tidewatch: missing Debian packages: ${missing[*]}" >&2
  echo "run as root:  apt-get update && $cmd" >&2
  exit 1
fi
echo "tidewatch: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
$cmd
