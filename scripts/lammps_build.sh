#!/usr/bin/env bash
# Builds LAMMPS with its SPH package from Debian's source package, once, into a cache folder.
#
# A benchmark tool for scripts/lammps_compare.sh, not a dependency of vdwsph. Debian's `lammps`
# binary lacks the SPH package (debian/rules still says PKG_USER-SPH, the pre-2021 name), so this
# fetches the same upstream version (apt-get source lammps, bookworm: 20220106.git7586adbb6a) and
# configures it with -D PKG_SPH=on.
#
# Flags: CMAKE_BUILD_TYPE=Release (-O3 -DNDEBUG) with the same g++ as vdwsph's own Release build,
# and the same instruction set: VDWSPH_LAMMPS_MARCH (lammps_compare.sh passes the -march of the
# vdwsph build it compares; cmake/arch.cmake picks x86-64-v4 or x86-64-v3, whichever the machine runs)
# adds -march=VALUE -ffp-contract=off, vdwsph's own pair, into its own build and binary
# (bin/lmp_sph-VALUE); unset, no -march (bin/lmp_sph). One compiler, one flag set. (Debian's
# package itself uses dpkg-buildflags, -O2.) Serial: no MPI, no OpenMP; the comparison runs both
# codes on one thread.
#
# The source index comes from a private apt configuration kept in the cache: every deb entry of
# the system's own apt sources (/etc/apt/sources.list, /etc/apt/sources.list.d/*.list and
# *.sources) whose suite is this system's release (VERSION_CODENAME of /etc/os-release, or
# CODENAME-*) becomes the same entry as deb-src, so the source package matches the installed
# binary package. No archive is named here, and nothing under /etc/apt is changed.
#
# Usage: scripts/lammps_build.sh            (prints the binary's path on its last line)
# Env:   VDWSPH_LAMMPS_CACHE  cache folder (default ~/.cache/vdwsph/lammps)
#        VDWSPH_LAMMPS_JOBS   parallel compile jobs (default 2)
#        VDWSPH_LAMMPS_MARCH  -march value (default none)
set -euo pipefail

cache="${VDWSPH_LAMMPS_CACHE:-$HOME/.cache/vdwsph/lammps}"
jobs="${VDWSPH_LAMMPS_JOBS:-2}"
march="${VDWSPH_LAMMPS_MARCH:-}"
bin="$cache/bin/lmp_sph${march:+-$march}"
builddir="$cache/build${march:+-$march}"
arch_flags="${march:+-march=$march -ffp-contract=off}"

log() { echo "[lammps_build] $*" >&2; }

# The help text lists the styles; read it whole (grep -q on a pipe would SIGPIPE lmp under pipefail).
has_sph() { [[ -x "$1" ]] && [[ "$("$1" -h 2>/dev/null || true)" == *sph/taitwater* ]]; }

if has_sph "$bin"; then
  log "cached: $bin"
  echo "$bin"
  exit 0
fi

for tool in cmake g++ make dpkg-source apt-get; do
  if ! command -v "$tool" >/dev/null; then
    if [[ "$tool" == dpkg-source && "$(id -u)" == 0 ]]; then
      log "installing dpkg-dev (for dpkg-source)"
      apt-get install -y --no-install-recommends dpkg-dev >&2
    else
      echo "lammps_build.sh: '$tool' not found (needs cmake, g++, make, dpkg-dev, apt)" >&2
      exit 1
    fi
  fi
done

mkdir -p "$cache"/{apt/lists/partial,apt/cache/archives/partial,src,bin}

# The system's own deb entries for its release, as deb-src lines (one-line format).
codename=$(. /etc/os-release && echo "${VERSION_CODENAME:-}")
if [[ -z "$codename" ]]; then
  echo "lammps_build.sh: /etc/os-release names no VERSION_CODENAME; cannot tell the release's" \
    "sources" >&2
  exit 1
fi
sources=(/etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources)
awk -v rel="$codename" '
  function ours(suite) { return suite == rel || index(suite, rel "-") == 1 }
  # one-line format: deb [options] URI SUITE COMPONENT...
  FILENAME !~ /\.sources$/ && $1 == "deb" {
    i = 2; opts = ""
    if ($2 ~ /^\[/) { while ($i !~ /\]$/) opts = opts $(i++) " "; opts = opts $(i++) " " }
    if (ours($(i + 1))) { $1 = ""; print "deb-src" $0 }
    next
  }
  # deb822 format: stanzas of Key: value lines, separated by blank lines
  FILENAME ~ /\.sources$/ {
    if (FNR == 1 || $0 ~ /^[ \t]*$/) flush()
    if ($0 ~ /^#/) next
    key = tolower($1); sub(/:$/, "", key); $1 = ""; sub(/^ +/, "")
    if (key == "types") types = $0; else if (key == "uris") uris = $0
    else if (key == "suites") suites = $0; else if (key == "components") comps = $0
    else if (key == "signed-by") signed = $0; else if (key == "enabled") enabled = $0
  }
  function flush(   nu, ns, u, s, k, uv, sv) {
    if (types ~ /(^| )deb( |$)/ && tolower(enabled) != "no") {
      nu = split(uris, uv, " "); ns = split(suites, sv, " ")
      for (u = 1; u <= nu; ++u) for (s = 1; s <= ns; ++s) if (ours(sv[s]))
        print "deb-src " (signed ~ /^\// ? "[signed-by=" signed "] " : "") uv[u] " " sv[s] " " comps
    }
    types = uris = suites = comps = signed = enabled = ""
  }
  END { flush() }
' $(for f in "${sources[@]}"; do [[ -f "$f" ]] && echo "$f"; done) >"$cache/apt/sources.list.tmp"
if [[ ! -s "$cache/apt/sources.list.tmp" ]]; then
  echo "lammps_build.sh: the apt sources (${sources[*]}) have no deb entry for release" \
    "'$codename'; configure one for apt first" >&2
  exit 1
fi
mv "$cache/apt/sources.list.tmp" "$cache/apt/sources.list"
apt_opts=(-o "Dir::Etc::SourceList=$cache/apt/sources.list" -o "Dir::Etc::SourceParts=/dev/null"
  -o "Dir::State::Lists=$cache/apt/lists" -o "Dir::Cache=$cache/apt/cache"
  -o "APT::Sandbox::User=root")

srcdir=$(find "$cache/src" -maxdepth 1 -type d -name 'lammps-*' | head -n 1)
if [[ -z "$srcdir" || ! -f "$srcdir/src/SPH/pair_sph_taitwater.cpp" ]]; then
  log "fetching the source package lammps ($(wc -l <"$cache/apt/sources.list") deb-src entries" \
    "from the system's sources for $codename)"
  apt-get "${apt_opts[@]}" update >&2
  (cd "$cache/src" && apt-get "${apt_opts[@]}" source lammps >&2)
  srcdir=$(find "$cache/src" -maxdepth 1 -type d -name 'lammps-*' | head -n 1)
  [[ -n "$srcdir" && -f "$srcdir/src/SPH/pair_sph_taitwater.cpp" ]] || {
    echo "lammps_build.sh: no src/SPH in the fetched source under $cache/src" >&2
    exit 1
  }
fi

log "configuring $srcdir (PKG_SPH=on, Release, serial, flags '$arch_flags')"
cmake -S "$srcdir/cmake" -B "$builddir" -D CMAKE_BUILD_TYPE=Release -D CMAKE_CXX_COMPILER=g++ \
  -D CMAKE_CXX_FLAGS="$arch_flags" \
  -D PKG_SPH=on -D BUILD_MPI=off -D BUILD_OMP=off -D BUILD_SHARED_LIBS=off -D BUILD_TOOLS=off \
  -D WITH_JPEG=off -D WITH_PNG=off -D WITH_GZIP=off -D WITH_FFMPEG=off -D LAMMPS_MACHINE=sph \
  >"$cache/configure.log" 2>&1 || {
  tail -n 30 "$cache/configure.log" >&2
  exit 1
}
log "building with -j$jobs (log: $builddir.log)"
nice cmake --build "$builddir" -j"$jobs" >"$builddir.log" 2>&1 || {
  tail -n 30 "$builddir.log" >&2
  exit 1
}
cp "$builddir/lmp_sph" "$bin.tmp" && mv "$bin.tmp" "$bin"
has_sph "$bin" || {
  echo "lammps_build.sh: $bin has no pair style sph/taitwater" >&2
  exit 1
}
log "built: $bin"
echo "$bin"
