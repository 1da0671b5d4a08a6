#!/usr/bin/env bash
# Installs every Debian 12 (bookworm) package hitch needs to build, test and benchmark.
# Idempotent: exits at once when all packages are installed; otherwise refreshes the package
# lists (only then) and installs the missing ones. Runs as root, or through sudo.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  coinor-libipopt-dev libeigen3-dev libboost-dev nlohmann-json3-dev libsqlite3-dev
  libcli11-dev libspdlog-dev libfmt-dev libtomlplusplus-dev libgeographiclib-dev
  libgtest-dev libgmock-dev libbenchmark-dev valgrind
  python3-can python3-canmatrix libreaderwriterqueue-dev libssl-dev
)

# Names of the packages in PACKAGES that are not fully installed.
missing_packages() {
  local installed
  installed="$(dpkg-query -W -f='${Package} ${Status}\n' "${PACKAGES[@]}" 2>/dev/null |
    awk '$2 == "install" && $3 == "ok" && $4 == "installed" { print $1 }' || true)"
  local p
  for p in "${PACKAGES[@]}"; do
    if ! grep -qx -- "$p" <<<"$installed"; then
      echo "$p"
    fi
  done
}

mapfile -t missing < <(missing_packages)
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"

if [[ "$(id -u)" -eq 0 ]]; then
  as_root=()
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo)
else
  echo "install-deps: must run as root or with sudo available" >&2
  exit 1
fi

apt_get() {
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -y -q "$@"
}

apt_get update
apt_get install --no-install-recommends "${missing[@]}"

mapfile -t still_missing < <(missing_packages)
if [[ ${#still_missing[@]} -ne 0 ]]; then
  echo "install-deps: still missing after install: ${still_missing[*]}" >&2
  exit 1
fi
echo "install-deps: done"
