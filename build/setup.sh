#!/usr/bin/env bash
# One idempotent set-up for a fresh Debian bookworm machine: system packages, a lean SUNDIALS
# (static CVODE archives and headers only), and the pinned Python environment in .venv.
# Each step is skipped when what it makes is already there, so a second run costs seconds.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
deps="$top/.deps"
mkdir -p "$deps"

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"
  elif command -v sudo >/dev/null; then sudo "$@"
  else echo "setup: needs root (or sudo) to run: $*" >&2; exit 1; fi
}

# --- system packages -------------------------------------------------------------------------
# libtbb12: the ecospy wheel (bench/bench_master.py) links it.
apt_pkgs=(build-essential cmake make libeigen3-dev libgtest-dev python3-venv binutils libtbb12
  libexpat1-dev)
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
# The rule of build/cmake/FreeFloatSundials.cmake: a prefix is usable when it has the CVODE
# headers of a double-precision SUNDIALS 6.x and the static archives CVODE links from.
usable_sundials() {
  local prefix=$1 cfg=$1/include/sundials/sundials_config.h lib dir found
  [ -f "$prefix/include/cvode/cvode.h" ] && [ -f "$cfg" ] || return 1
  grep -Eq '^#define SUNDIALS_VERSION_MAJOR +6([^0-9]|$)' "$cfg" || return 1
  grep -q '^#define SUNDIALS_DOUBLE_PRECISION 1' "$cfg" || return 1
  for lib in cvode arkode nvecserial sunmatrixdense sunlinsoldense; do
    found=
    for dir in lib lib64 "lib/$(gcc -print-multiarch)"; do
      [ -f "$prefix/$dir/libsundials_$lib.a" ] && found=1
    done
    [ -n "$found" ] || return 1
  done
}
# An existing install wins: SUNDIALS_ROOT (which must then be usable), /usr/local or /usr.
# Otherwise the Debian package libsundials-dev is unpacked (not installed: installing it pulls
# ~150 packages such as PETSc and OpenMPI) into .deps/sundials; only its headers and .a are used.
if [ -n "${SUNDIALS_ROOT:-}" ]; then
  usable_sundials "$SUNDIALS_ROOT" || {
    echo "setup: SUNDIALS_ROOT=$SUNDIALS_ROOT has no static double-precision CVODE 6.x" \
      "(include/cvode/cvode.h, lib*/libsundials_cvode.a, ...)" >&2; exit 1; }
  echo "setup: using SUNDIALS_ROOT=$SUNDIALS_ROOT"
elif usable_sundials /usr/local; then
  echo "setup: using the SUNDIALS in /usr/local"
elif usable_sundials /usr; then
  echo "setup: using the system SUNDIALS"
elif ! usable_sundials "$deps/sundials/usr"; then
  echo "setup: unpacking libsundials-dev into .deps/sundials"
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  ( cd "$tmp" && apt-get download libsundials-dev 2>/dev/null ) || {
    as_root apt-get update -qq; ( cd "$tmp" && apt-get download libsundials-dev ); }
  rm -rf "$deps/sundials"
  dpkg-deb -x "$tmp"/libsundials-dev_*.deb "$deps/sundials"
  usable_sundials "$deps/sundials/usr" || {
    echo "setup: the unpacked libsundials-dev is not a static double-precision CVODE 6.x" >&2
    exit 1; }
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
