#!/usr/bin/env bash
# Pair throughput of vdwsph's RHS against LAMMPS's SPH pair styles, same lattice, same pairs,
# same machine, same session (docs/lammps_comparison.md).
#
# Definition, for both codes:
#   pair interactions per second = P(c) x passes / t
#   P(c)   = number of unordered pairs {i, j}, i != j, with r_ij^2 < c^2 (each pair once),
#   passes = sweeps over the pairs per step / per RHS evaluation,
#   t      = wall time per LAMMPS step in its Pair section / per vdwsph SphRhs::evaluate().
# vdwsph keeps full lists (i,j and j,i both: 2 P(c) kernel calls per pass), LAMMPS's
# sph/taitwater a half list with newton on (P(c) calls) and sph/rhosum a full list (2 P(c)): each
# pass is credited P(c), whatever the list. LAMMPS: 2 passes (rhosum, taitwater). vdwsph: 1 pass
# over the pilot list (h0) + 3 over the final list (max(h, H)): pilot density; rho and rho^H;
# grad v, grad T, grad rho^H and lap rho^H (one fused sweep); forces and heating.
#
# Same pairs: vdwsph runs with kernel.h0 = kernel.H0 = c and adke.enabled = false, so every one of
# its lists holds exactly the P(c) pairs LAMMPS sees with cutoff c (all terms on). Both codes read
# the same coordinates (the timer writes LAMMPS's data file, 17 digits) and the script checks
# that LAMMPS's own count (compute coord/atom) equals vdwsph's. vdwsph reuses its skin lists while
# the particles stay put, so at rest neither code builds a list in the timed part (LAMMPS's builds
# are outside Pair; with sph/stationary it builds none); the builds are timed apart. Also reported, not compared: the
# paper's configuration (h0 = 3.12, H0 = 6.24, ADKE on).
#
# Box: L = 60 x side/30 (the default drop's 60 for 900 particles, scaled so the drop stays the same
# fraction of the box). One thread for both (OMP_NUM_THREADS=1, serial LAMMPS).
#
# Usage: scripts/lammps_compare.sh [BUILD_DIR] [--sizes "900 3600 14400"] [--cutoffs "3.12 6.24"]
#                                  [--rounds R] [--out DIR] [--integrator sph/stationary|sph]
#                                  [--skin S]
#   BUILD_DIR  a configured vdwsph Release build dir (default build/); its vdwsph_lib is rebuilt
#              (nice, -j2) unless VDWSPH_SKIP_LIB_BUILD=1, so the timer and the library it links
#              are compiled from the same headers.
#   --rounds   the whole size x cutoff sweep is repeated R times (default 3), the two codes
#              alternating, and medians are taken over rounds: a shared machine's load moves.
#   --out      results folder (default BUILD_DIR/lammps_compare): results.json, results.md, raw/.
#   --skin     the neighbor skin of both codes (default 0.1: LAMMPS's `neighbor 0.1 bin`, and
#              vdwsph's candidate lists through the timer's --skin; the RHS's own default is
#              0.1 h0). Both lists then hold the pairs within c + skin, which the loops test.
# Env: VDWSPH_LAMMPS_CACHE (see scripts/lammps_build.sh).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
sizes="900 3600 14400"
cutoffs="3.12 6.24"
rounds=3
out=""
integrator="sph/stationary"
skin=0.1
while [[ $# -gt 0 ]]; do
  case "$1" in
  --sizes) sizes="$2"; shift 2 ;;
  --cutoffs) cutoffs="$2"; shift 2 ;;
  --rounds) rounds="$2"; shift 2 ;;
  --out) out="$2"; shift 2 ;;
  --integrator) integrator="$2"; shift 2 ;;
  --skin) skin="$2"; shift 2 ;;
  -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
  -*) echo "lammps_compare.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  *) build="$(cd "$1" && pwd)"; shift ;;
  esac
done
out="${out:-$build/lammps_compare}"
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "lammps_compare.sh: --rounds must be a positive integer, got '$rounds'" >&2; exit 2; }
[[ "$integrator" == sph || "$integrator" == sph/stationary ]] ||
  { echo "lammps_compare.sh: --integrator must be sph or sph/stationary, got '$integrator'" >&2; exit 2; }
for n in $sizes; do
  side=$(awk -v n="$n" 'BEGIN { s = int(sqrt(n) + 0.5); print (s * s == n && s >= 2) ? s : "" }')
  [[ -n "$side" ]] || { echo "lammps_compare.sh: size $n is not a square number >= 4" >&2; exit 2; }
done
[[ -f "$build/CMakeCache.txt" ]] ||
  { echo "lammps_compare.sh: $build is not a configured build dir (cmake -S . -B $build -DCMAKE_BUILD_TYPE=Release)" >&2; exit 2; }
grep -q '^CMAKE_BUILD_TYPE:STRING=Release$' "$build/CMakeCache.txt" ||
  echo "lammps_compare.sh: warning: $build is not a Release build; the numbers will not be comparable" >&2
mkdir -p "$out/raw"
cat /proc/loadavg >"$out/raw/load_start.txt"
log() { echo "[lammps_compare] $*" >&2; }

# 1. LAMMPS (cached), built for the instruction set of the vdwsph build it is compared with.
# The -march is the engine's (cmake/engine.cmake: the pair loops' objects only).
march=$(cat "$build/CMakeFiles/vdwsph_engine.dir/flags.make" \
  "$build/CMakeFiles/vdwsph_lib.dir/flags.make" 2>/dev/null | sed -n 's/^CXX_FLAGS = //p' |
  grep -o -- '-march=[^ ]*' | head -n 1 | cut -d= -f2 || true)
log "LAMMPS with -march=${march:-(none)}, as $build"
lmp=$(VDWSPH_LAMMPS_MARCH="$march" "$root/scripts/lammps_build.sh" | tail -n 1)

# 2. vdwsph library and the timer, compiled with the library's own flags (minus -Werror).
# A source edited while the build runs can leave an object compiled from the old header but
# newer than the new one, which make never rebuilds (and the timer then disagrees with the
# library about a class layout): such a build is thrown away and redone, up to 3 times.
flags_make="$build/CMakeFiles/vdwsph_lib.dir/flags.make"
link_txt="$build/CMakeFiles/vdwsph.dir/link.txt"
timer="$out/vdwsph_pair_timer"
stamp="$out/raw/build.stamp"
for try in 1 2 3; do
  touch "$stamp"
  sleep 1 # mtimes of files edited in the same second as the stamp would not compare newer
  if [[ "${VDWSPH_SKIP_LIB_BUILD:-0}" != 1 ]]; then
    log "building vdwsph_lib in $build"
    nice cmake --build "$build" -j2 --target vdwsph_lib >"$out/raw/vdwsph_lib_build.log" 2>&1 ||
      { tail -n 30 "$out/raw/vdwsph_lib_build.log" >&2; exit 1; }
  fi
  [[ -f "$flags_make" && -f "$link_txt" && -f "$build/libvdwsph.a" ]] ||
    { echo "lammps_compare.sh: $build has no built vdwsph_lib (missing $flags_make, $link_txt or libvdwsph.a)" >&2; exit 1; }
  cxx_flags=$(sed -n 's/^CXX_FLAGS = //p' "$flags_make" | sed 's/-Werror//g')
  cxx_incs=$(sed -n 's/^CXX_INCLUDES = //p' "$flags_make")
  cxx_defs=$(sed -n 's/^CXX_DEFINES = //p' "$flags_make")
  libs=$(sed -e 's/.* -o vdwsph //' "$link_txt")
  log "compiling the timer: g++ $cxx_flags"
  # Run in the build dir: link.txt names libvdwsph.a relative to it.
  (cd "$build" && eval nice g++ $cxx_flags $cxx_defs $cxx_incs \
    "$root/bench/lammps/vdwsph_pair_timer.cpp" -o "$timer" $libs)
  changed=$(find "$root/include" "$root/src" "$root/bench/lammps" -newer "$stamp" -type f | head -n 5)
  [[ -z "$changed" ]] && break
  if [[ "${VDWSPH_SKIP_LIB_BUILD:-0}" == 1 || $try == 3 ]]; then
    echo "lammps_compare.sh: sources changed during the build ($changed); rerun when the tree is quiet" >&2
    exit 1
  fi
  log "sources changed during the build (${changed//$'\n'/ }): rebuilding what was compiled meanwhile"
  find "$build/CMakeFiles/vdwsph_lib.dir" -name '*.o' -newer "$stamp" -delete
done

# 3. The runs: rounds x sizes x cutoffs, vdwsph then LAMMPS on the same data file.
export OMP_NUM_THREADS=1
case_file="$root/cases/default_drop.toml"
for ((r = 1; r <= rounds; ++r)); do
  for n in $sizes; do
    side=$(awk -v n="$n" 'BEGIN { print int(sqrt(n) + 0.5) }')
    L=$(awk -v s="$side" 'BEGIN { print 60 * s / 30 }')
    for c in $cutoffs; do
      tag="n${n}_c${c}_r${r}"
      log "round $r: N = $n, cutoff $c (box $L)"
      "$timer" --case "$case_file" --side "$side" --box "$L" --h0 "$c" --H0 "$c" --adke off \
        --skin "$skin" \
        --lammps-data "$out/raw/$n.data" >"$out/raw/vdwsph_$tag.json"
      # Steps for about 0.3 s per repetition at 30 M pair interactions/s.
      pairs=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['pairs_brute_force_h0'])" "$out/raw/vdwsph_$tag.json")
      steps=$(awk -v p="$pairs" 'BEGIN { s = int(0.3 * 3e7 / (2 * p)); print s < 5 ? 5 : s }')
      rho0=$(python3 -c "print(0.8 / 0.78**2)")
      "$lmp" -in "$root/bench/lammps/sph_pair.in" -log none -screen "$out/raw/lammps_$tag.log" \
        -var data "$out/raw/$n.data" -var cut "$c" -var rho0 "$rho0" -var steps "$steps" \
        -var reps 5 -var integrator "$integrator" -var skin "$skin"
    done
    # The paper's configuration (vdwsph only): h0 = 3.12, H0 = 2 h0, ADKE on.
    "$timer" --case "$case_file" --side "$side" --box "$L" --h0 3.12 --H0 6.24 --adke on \
      >"$out/raw/vdwsph_paper_n${n}_r${r}.json"
  done
done

# 4. Medians, the ratio, results.json and results.md (exit 1 when the pair counts disagree).
status=0
python3 "$root/bench/lammps/summarize.py" --raw "$out/raw" --sizes "$sizes" --cutoffs "$cutoffs" \
  --rounds "$rounds" --integrator "$integrator" --lammps "$lmp" --timer-flags "$cxx_flags" \
  --json "$out/results.json" --md "$out/results.md" || status=$?
[[ -f "$out/results.md" ]] && cat "$out/results.md"
log "wrote $out/results.json and $out/results.md"
exit "$status"
