#!/usr/bin/env bash
# One idempotent set-up for a fresh Debian bookworm machine: system packages, a lean SUNDIALS
# (static CVODE archives and headers only), and the pinned Python environment in .venv.
# Each step is skipped when what it makes is already there, so a second run costs seconds.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
deps="$top/.deps"
mkdir -p "$deps"

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

# --- system packages -------------------------------------------------------------------------
apt_pkgs=(build-essential cmake make libeigen3-dev libgtest-dev python3-venv binutils)
missing=()
for p in "${apt_pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
fi

# --- SUNDIALS (CVODE) ------------------------------------------------------------------------
# An existing install wins: SUNDIALS_ROOT, or a system cvode with its static archive. Otherwise
# the Debian package libsundials-dev is unpacked (not installed: installing it pulls ~150
# packages such as PETSc and OpenMPI) into .deps/sundials; only its headers and .a are used.
if [ -n "${SUNDIALS_ROOT:-}" ]; then
  echo "setup: using SUNDIALS_ROOT=$SUNDIALS_ROOT"
elif [ -f /usr/include/cvode/cvode.h ] && [ -f /usr/lib/x86_64-linux-gnu/libsundials_cvode.a ]; then
  echo "setup: using the system SUNDIALS"
elif [ ! -f "$deps/sundials/usr/include/cvode/cvode.h" ]; then
  echo "setup: unpacking libsundials-dev into .deps/sundials"
  tmp=$(mktemp -d)
  ( cd "$tmp" && apt-get download libsundials-dev 2>/dev/null ) || {
    as_root apt-get update -qq; ( cd "$tmp" && apt-get download libsundials-dev ); }
  rm -rf "$deps/sundials"
  dpkg-deb -x "$tmp"/libsundials-dev_*.deb "$deps/sundials"
  rm -rf "$tmp"
fi

# --- Python environment ----------------------------------------------------------------------
py=python3
stamp="$top/.venv/.requirements.sha"
want=$(cat requirements.txt pyproject.toml | sha256sum | cut -d' ' -f1)
if [ ! -x "$top/.venv/bin/python" ]; then
  "$py" -m venv "$top/.venv"
fi
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: installing the pinned Python environment into .venv"
  "$top/.venv/bin/python" -m pip install -q --upgrade pip >/dev/null
  "$top/.venv/bin/python" -m pip install -q -r requirements.txt
  "$top/.venv/bin/python" -m pip install -q --no-deps -e . >"$top/.venv/install-editable.log" 2>&1 || { cat "$top/.venv/install-editable.log"; exit 1; }
  echo "$want" > "$stamp"
fi
echo "setup: done"
