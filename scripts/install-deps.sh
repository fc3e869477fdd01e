#!/usr/bin/env bash
# Installs the Debian packages listed in scripts/debian-packages.txt that are not
# installed yet, then the npm packages pinned in scripts/npm/package-lock.json (the
# Khronos glTF validator the tests run) into scripts/npm/node_modules with `npm ci`.
# A second run finds nothing missing, touches no network and takes well under 2 s.
# Works as root, or through sudo; fails with a clear message otherwise.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
list="$here/debian-packages.txt"

mapfile -t packages < <(sed -e 's/#.*//' -e 's/[[:space:]]//g' "$list" | grep -v '^$')

missing=()
for p in "${packages[@]}"; do
  status="$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)"
  if [[ "$status" != "install ok installed" ]]; then
    missing+=("$p")
  fi
done

# npm (with node) comes from Debian unless the machine already has one on PATH.
if ! command -v npm >/dev/null 2>&1; then
  missing+=(npm)
fi

# The npm packages: installed when node_modules does not hold the pinned versions.
npm_dir="$here/npm"
npm_pinned() {
  local lock="$npm_dir/package-lock.json" want have
  want="$(sed -n '/"node_modules\/gltf-validator"/,/}/s/.*"version": "\([^"]*\)".*/\1/p' "$lock")"
  have="$(sed -n '0,/"version"/s/^ *"version": "\([^"]*\)".*/\1/p' \
    "$npm_dir/node_modules/gltf-validator/package.json" 2>/dev/null || true)"
  [[ -n "$want" && "$want" == "$have" ]]
}
install_npm() {
  if npm_pinned; then
    return 0
  fi
  echo "install-deps: npm ci in scripts/npm (gltf-validator, pinned in package-lock.json)"
  (cd "$npm_dir" && npm ci --no-audit --no-fund --loglevel=error) ||
    { echo "install-deps: error: npm ci failed in $npm_dir" >&2; exit 1; }
}

if [[ ${#missing[@]} -eq 0 ]]; then
  install_npm
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} missing package(s): ${missing[*]}"

if [[ "$(id -u)" -eq 0 ]]; then
  run=()
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
  run=(sudo)
elif command -v sudo >/dev/null 2>&1 && [[ -t 0 ]]; then
  run=(sudo)
else
  echo "install-deps: error: need root or sudo to install: ${missing[*]}" >&2
  echo "install-deps: run as root, or install them by hand with apt-get install" >&2
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive
"${run[@]}" apt-get update -q
"${run[@]}" apt-get install -y -q "${missing[@]}"
install_npm
echo "install-deps: done"
