#!/usr/bin/env bash
# Installs the Debian packages tidewatch needs, if any is missing.
# As root it runs apt-get; otherwise it prints the exact command to run and fails.
set -euo pipefail
packages=(build-essential cmake pkg-config
          libopencv-dev libopencv-contrib-dev libeigen3-dev nlohmann-json3-dev libcli11-dev
          libyaml-cpp-dev libmatio-dev libgtest-dev libgmock-dev libbenchmark-dev)
if [ "${1:-}" = "--with-pcl" ]; then packages+=(libpcl-dev); fi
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
