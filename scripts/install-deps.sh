#!/usr/bin/env bash
# Installs every build, test and run dependency of shearjam from Debian 12 packages (run as root).
# Idempotent: re-running only checks. SHEARJAM_WITH_BROWSER=1 also installs chromium + node for the
# dashboard's browser tests; SHEARJAM_WITH_NODE=1 only node + npm (the dashboard's bundle);
# SHEARJAM_WITH_LAMMPS=1 installs the LAMMPS reference for bench/.
set -euo pipefail
pkgs=(build-essential cmake pkg-config git ca-certificates clang-format
      libeigen3-dev libceres-dev libsqlite3-dev sqlite3 libcpp-httplib-dev nlohmann-json3-dev
      libhdf5-dev hdf5-tools libgtest-dev libgmock-dev libcli11-dev libspdlog-dev python3 python3-venv python3-setuptools python3-pip faketime curl
      clang libclang-rt-14-dev libomp-dev)  # clang: the ASan/UBSan and libFuzzer builds
[ "${SHEARJAM_WITH_BROWSER:-0}" = 1 ] && pkgs+=(chromium nodejs npm)
[ "${SHEARJAM_WITH_NODE:-0}" = 1 ] && pkgs+=(nodejs npm)
[ "${SHEARJAM_WITH_LAMMPS:-0}" = 1 ] && pkgs+=(lammps)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# node/npm may come from elsewhere than Debian (e.g. a preinstalled node): accept a working one.
if printf '%s\n' "${missing[@]:-}" | grep -qx nodejs && command -v node >/dev/null; then
  missing=("${missing[@]/nodejs}"); fi
if printf '%s\n' "${missing[@]:-}" | grep -qx npm && command -v npm >/dev/null; then
  missing=("${missing[@]/npm}"); fi
read -r -a missing <<<"${missing[*]:-}"
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" != 0 ]; then
    echo "install-deps: missing packages (${missing[*]}); run as root or install them" >&2; exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
echo "install-deps: all dependencies present"
