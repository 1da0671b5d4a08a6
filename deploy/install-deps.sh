#!/usr/bin/env bash
# Installs everything hitch needs to build, test and benchmark on Debian 12 (bookworm):
#  1. the Debian packages below (Chromium for the dashboard's browser tests among them);
#  2. the Node packages of the dashboard (web/) and of its browser tests (tests/web/), with
#     `npm ci` from their package-lock.json files.
# Node.js >= 20.19 with npm must already be there (Vite 7 needs it; Debian 12's own nodejs is
# 18, too old): a missing or older Node is an error that says so, not a half-built dashboard.
# Idempotent: the package lists are refreshed only when a package is missing, and `npm ci`
# runs only when a folder's node_modules was not installed from its current lock file.
# Runs as root, or through sudo (only apt-get needs it).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  coinor-libipopt-dev libeigen3-dev libboost-dev nlohmann-json3-dev libsqlite3-dev
  libcli11-dev libspdlog-dev libfmt-dev libtomlplusplus-dev libgeographiclib-dev
  libgtest-dev libgmock-dev libbenchmark-dev valgrind
  python3-can python3-canmatrix libreaderwriterqueue-dev libssl-dev
  chromium
)
NODE_MIN="20.19"                 # web/package.json "engines"
NODE_FOLDERS=(web tests/web)     # relative to the repository root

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

install_debian_packages() {
  local missing still_missing
  mapfile -t missing < <(missing_packages)
  if [[ ${#missing[@]} -eq 0 ]]; then
    echo "install-deps: all ${#PACKAGES[@]} Debian packages already installed"
    return
  fi
  echo "install-deps: installing ${missing[*]}"

  local as_root
  if [[ "$(id -u)" -eq 0 ]]; then
    as_root=()
  elif command -v sudo >/dev/null 2>&1; then
    as_root=(sudo)
  else
    echo "install-deps: must run as root or with sudo available" >&2
    exit 1
  fi
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -y -q update
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -y -q install \
    --no-install-recommends "${missing[@]}"

  mapfile -t still_missing < <(missing_packages)
  if [[ ${#still_missing[@]} -ne 0 ]]; then
    echo "install-deps: still missing after install: ${still_missing[*]}" >&2
    exit 1
  fi
}

# Fails with what to do unless node >= NODE_MIN and npm are on PATH.
check_node() {
  local how="install Node.js >= ${NODE_MIN} with npm (e.g. the nodejs package of the NodeSource"
  how+=" repository for Debian 12), or build without the dashboard and its browser tests:"
  how+=" bash deploy/build.sh -DHITCH_BUILD_WEB=OFF -DHITCH_WEB_TESTS=OFF"
  if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
    echo "install-deps: Node.js and npm are needed to build the dashboard (web/) and run its" \
      "browser tests, and were not found; ${how}" >&2
    exit 1
  fi
  local version
  version="$(node --version)"
  version="${version#v}"
  if [[ "$(printf '%s\n%s\n' "$NODE_MIN" "$version" | sort -V | head -n1)" != "$NODE_MIN" ]]; then
    echo "install-deps: node ${version} is too old: the dashboard's build (Vite 7) needs" \
      ">= ${NODE_MIN}; ${how}" >&2
    exit 1
  fi
}

# npm ci in each folder whose node_modules does not come from its current package-lock.json.
# The stamp is a copy of the lock file that npm ci installed from.
install_node_packages() {
  local root folder stamp
  root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  for folder in "${NODE_FOLDERS[@]}"; do
    stamp="$root/$folder/node_modules/.hitch-installed-lock.json"
    if [[ -f "$stamp" ]] && cmp -s "$stamp" "$root/$folder/package-lock.json"; then
      echo "install-deps: $folder/node_modules is up to date"
      continue
    fi
    echo "install-deps: npm ci in $folder"
    npm ci --prefix "$root/$folder" --no-audit --no-fund --loglevel=error
    cp "$root/$folder/package-lock.json" "$stamp"
  done
}

install_debian_packages
check_node
install_node_packages
echo "install-deps: done"
