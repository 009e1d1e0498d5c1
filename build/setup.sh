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
# MinGW-w64 (win32 thread model: nothing to import from winpthread) builds the win64 binaries,
# Wine runs their tests (DESIGN §12); libtbb12: the ecospy wheel links it; python3-dev: the
# headers the master's C stepping loop (setup.py) compiles against; ccache: the test that builds
# every FMU from its sources/ compiles their shared files once (tests/py/test_fmu_sources.py);
# chromium: the replay page's tests open it in Debian's headless Chromium (tests/py/browser.py).
apt_pkgs=(build-essential cmake make libeigen3-dev libgtest-dev python3-venv binutils libtbb12
  python3-dev ccache chromium
  libexpat1-dev g++-mingw-w64-x86-64-win32 gcc-mingw-w64-x86-64-win32 wine64)
missing=()
for p in "${apt_pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# npm (with Node.js) bundles three.js for the replay page below; a Node.js already on the PATH
# (with its npm) is used as it is.
command -v npm >/dev/null || missing+=(nodejs npm)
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

# --- SUNDIALS for win64 -------------------------------------------------------------------
# Built once from Debian's source package of the same SUNDIALS version (apt-get source, with a
# deb-src entry of our own), with the MinGW-w64 toolchain, into .deps/sundials-win64: static
# CVODE, ARKODE, serial N_Vector, dense SUNMatrix and SUNLinearSolver only. Also kept: the source
# tree (.deps/src) and sundials_sources.txt, the C files of libsundials_cvode.a and
# libsundials_arkode.a, which is the SUNDIALS subset the plant FMU ships in sources/.
sundials_version() {  # the SUNDIALS_VERSION of a usable prefix
  sed -n 's/^#define SUNDIALS_VERSION "\(.*\)"/\1/p' "$1/include/sundials/sundials_config.h"
}
host_prefix=${SUNDIALS_ROOT:-}
for p in /usr/local /usr "$deps/sundials/usr"; do
  [ -n "$host_prefix" ] || ! usable_sundials "$p" || host_prefix=$p
done
want_ver=$(sundials_version "$host_prefix")
win="$deps/sundials-win64"
if [ "$(sundials_version "$win" 2>/dev/null)" != "$want_ver" ] || \
   [ ! -f "$win/sundials_sources.txt" ] || [ ! -f "$win/lib/libsundials_arkode.a" ]; then
  deb_ver=$(apt-cache show libsundials-dev 2>/dev/null | sed -n 's/^Version: //p' | \
    while read -r v; do case $v in "$want_ver"+*|"$want_ver"-*) echo "$v";; esac; done | head -1)
  [ -n "$deb_ver" ] || { echo "setup: Debian has no SUNDIALS $want_ver source to build" \
    "CVODE for win64 (the host SUNDIALS is $want_ver, in $host_prefix)" >&2; exit 1; }
  echo "setup: building CVODE and ARKODE $deb_ver for win64 into .deps/sundials-win64"
  src_list=/etc/apt/sources.list.d/freefloat-src.sources
  if [ ! -f "$src_list" ]; then
    uri=$(sed -n 's/^URIs: *//p' /etc/apt/sources.list.d/debian.sources 2>/dev/null | head -1)
    printf 'Types: deb-src\nURIs: %s\nSuites: %s\nComponents: main\nSigned-By: %s\n' \
      "${uri:-http://deb.debian.org/debian}" "$(. /etc/os-release && echo "$VERSION_CODENAME")" \
      /usr/share/keyrings/debian-archive-keyring.gpg > "$deps/freefloat-src.sources"
    as_root cp "$deps/freefloat-src.sources" "$src_list"
  fi
  # Only our deb-src list is refreshed; the others stay as they are.
  as_root apt-get update -qq -o Dir::Etc::SourceList="$src_list" -o Dir::Etc::SourceParts=- \
    -o APT::Get::List-Cleanup=0
  rm -rf "$deps/src" "$win"
  mkdir -p "$deps/src"
  ( cd "$deps/src" && apt-get source -qq --download-only "sundials=$deb_ver" 2>/dev/null &&
    dpkg-source -x --no-check sundials_*.dsc sundials >/dev/null && rm -f sundials_* ) || {
    echo "setup: could not fetch and unpack the Debian source of sundials=$deb_ver" \
      "(deb-src list $src_list)" >&2; exit 1; }
  bw="$deps/src/build-win64"
  cmake -S "$deps/src/sundials" -B "$bw" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_TOOLCHAIN_FILE="$top/build/cmake/mingw-w64-x86_64.cmake" \
    -DBUILD_SHARED_LIBS=OFF -DBUILD_STATIC_LIBS=ON -DBUILD_CVODE=ON -DBUILD_ARKODE=ON \
    -DBUILD_CVODES=OFF -DBUILD_IDA=OFF -DBUILD_IDAS=OFF -DBUILD_KINSOL=OFF \
    -DEXAMPLES_ENABLE_C=OFF -DEXAMPLES_INSTALL=OFF -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
    >"$deps/src/build-win64.log" 2>&1 || { cat "$deps/src/build-win64.log"; exit 1; }
  cmake --build "$bw" -j "$(nproc)" --target sundials_cvode_static sundials_arkode_static \
    sundials_nvecserial_static \
    sundials_sunmatrixdense_static sundials_sunlinsoldense_static \
    >>"$deps/src/build-win64.log" 2>&1 || { cat "$deps/src/build-win64.log"; exit 1; }
  mkdir -p "$win/lib"
  cp -r "$deps/src/sundials/include" "$win/include"
  cp "$bw"/include/sundials/*.h "$win/include/sundials/"
  for lib in cvode arkode nvecserial sunmatrixdense sunlinsoldense; do
    cp "$bw/bin/libsundials_$lib.a" "$win/lib/"
  done
  # The C file of each object of libsundials_cvode.a and _arkode.a (the others are subsets).
  { x86_64-w64-mingw32-ar t "$win/lib/libsundials_cvode.a"
    x86_64-w64-mingw32-ar t "$win/lib/libsundials_arkode.a"; } | python3 -c '
import json, os, sys
src = os.path.realpath(sys.argv[1])
files = {os.path.basename(e["file"]) + ".obj": os.path.relpath(e["file"], src)
         for e in json.load(open(sys.argv[2]))}
print("\n".join(sorted({files[m.strip()] for m in sys.stdin if m.strip()})))
' "$deps/src/sundials" "$bw/compile_commands.json" > "$win/sundials_sources.txt.tmp"
  mv "$win/sundials_sources.txt.tmp" "$win/sundials_sources.txt"
  rm -rf "$bw"
fi

# --- Python environment ----------------------------------------------------------------------
py=python3
stamp="$top/.venv/.requirements.sha"
want=$(cat requirements.txt pyproject.toml setup.py freefloat/cosim/stepping/_stepper.c | sha256sum | cut -d' ' -f1)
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
# --- three.js for the replay page (DESIGN §14) -----------------------------------------------
# freefloat/view/vendor/three.bundle.js: three.js and its OrbitControls addon (MIT licence,
# copied beside it) as one IIFE script, bundled by esbuild from freefloat/view/js/three_entry.js;
# the package inlines it into every replay.html, which therefore needs no network. Exact
# versions; rebuilt only when the bundle's first line names other versions or another entry.
three_ver=0.187.0
esbuild_ver=0.28.2
vendor="$top/freefloat/view/vendor"
entry_sha=$(sha256sum "$top/freefloat/view/js/three_entry.js" | cut -c1-12)
banner="/* three.js $three_ver and addons (MIT licence: three.LICENSE), bundled by esbuild $esbuild_ver from three_entry.js $entry_sha */"
if [ "$(head -n 1 "$vendor/three.bundle.js" 2>/dev/null)" != "$banner" ] || \
   [ ! -f "$vendor/three.LICENSE" ]; then
  echo "setup: bundling three.js $three_ver into freefloat/view/vendor"
  npm_dir="$deps/npm-three-$three_ver"
  if [ ! -x "$npm_dir/node_modules/.bin/esbuild" ] || \
     [ ! -f "$npm_dir/node_modules/three/build/three.module.js" ]; then
    mkdir -p "$npm_dir"
    echo '{"private": true}' > "$npm_dir/package.json"
    npm install --prefix "$npm_dir" --no-save --no-package-lock --no-audit --no-fund \
      --loglevel=error "three@$three_ver" "esbuild@$esbuild_ver" >/dev/null
  fi
  mkdir -p "$vendor"
  NODE_PATH="$npm_dir/node_modules" "$npm_dir/node_modules/.bin/esbuild" \
    "$top/freefloat/view/js/three_entry.js" --bundle --minify --format=iife --global-name=THREE \
    --target=es2020 --legal-comments=none --log-level=warning \
    --banner:js="$banner" --outfile="$vendor/three.bundle.js.tmp"
  cp "$npm_dir/node_modules/three/LICENSE" "$vendor/three.LICENSE"
  mv "$vendor/three.bundle.js.tmp" "$vendor/three.bundle.js"
fi
echo "setup: done"
