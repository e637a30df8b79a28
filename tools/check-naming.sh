#!/bin/sh
# Counts violations of the naming rule (CONTRIBUTING.md, `.clang-tidy`) per module.
#
#   tools/check-naming.sh [BUILD_DIR] [-v] [-m MODULE] [--strict]
#
# Runs clang-tidy (Debian clang-tidy 14) with only readability-identifier-naming over every
# translation unit of the project in BUILD_DIR/compile_commands.json (default build/release;
# configure it first, CMake writes the file), with the project's headers included. Each
# violation is counted once (by file, line and column, however many translation units include
# it) and attributed to the module of the file it is in. Prints the count per module and the
# total; with -v also every violation. JOBS (default 2) clang-tidy processes run at once.
# The configuration is the root .clang-tidy plus, in the directories of the C and Fortran ABIs
# (constitutive/capi, constitutive/umat, tests/umat), a .clang-tidy that exempts their C names
# (lode_*, umat_, vumat_) and inherits the rest; CONFIG names one configuration file to use
# for every file instead. In those C-ABI directories a function with a C name that is not
# extern "C" is a violation too (found with clang-query). Exit status 0: the count is a report,
# not a gate.
# -m MODULE: only that module's translation units, and only its count (much faster).
# --strict: a gate: exit status 1 when the count printed is not zero, 77 (ctest's skip) when
# clang-tidy is not installed. tests/naming/CMakeLists.txt runs `-m MODULE --strict` for each
# module at zero (label naming).
set -eu

ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=build/release
VERBOSE=0
MODULE=
STRICT=0
while [ $# -gt 0 ]; do
  a=$1
  shift
  case "$a" in
    -v) VERBOSE=1 ;;
    -m) MODULE=${1:?-m needs a module}; shift ;;
    --strict) STRICT=1 ;;
    -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
    *) BUILD=$a ;;
  esac
done
case "$BUILD" in /*) ;; *) BUILD=$ROOT/$BUILD ;; esac
DB=$BUILD/compile_commands.json
if [ ! -f "$DB" ]; then
  echo "check-naming: $DB not found; configure first: cmake -S . -B $BUILD" >&2
  exit 2
fi
TIDY=$(command -v clang-tidy-14 || command -v clang-tidy || true)
if [ -z "$TIDY" ]; then
  echo "check-naming: clang-tidy not found (apt-get install clang-tidy)" >&2
  if [ "$STRICT" = 1 ]; then exit 77; fi
  exit 2
fi
JOBS=${JOBS:-2}
CONFIG_ARG=
if [ -n "${CONFIG:-}" ]; then CONFIG_ARG=--config-file=$CONFIG; fi
QUERY=$(command -v clang-query-14 || command -v clang-query || true)
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT

# C and C++ translation units of the project itself (not generated files, not third-party code).
/usr/bin/python3 - "$DB" "$ROOT" "$MODULE" > "$OUT/files" <<'PY'
import json, os, sys
db, root, only = sys.argv[1], sys.argv[2], sys.argv[3]
seen = set()
for e in json.load(open(db)):
    f = os.path.normpath(os.path.join(e["directory"], e["file"]))
    rel = os.path.relpath(f, root)
    if rel.startswith("..") or rel.startswith("build"):
        continue
    if rel.split("/")[0] not in ("calibration", "constitutive", "dem", "sweep", "scene", "tools", "python", "tests", "bench"):
        continue
    if only and rel.split("/")[0] != only:
        continue
    if os.path.splitext(f)[1] not in (".c", ".cc", ".cpp", ".cxx"):
        continue  # Fortran sources of the ABI tests: not C or C++, clang-tidy cannot parse them
    if f not in seen:
        seen.add(f)
        print(f)
PY

# One clang-tidy per file, JOBS at a time; each writes its own log.
n=0
while read -r f; do
  n=$((n + 1))
  echo "$f" > "$OUT/tu.$n"
done < "$OUT/files"
ls "$OUT"/tu.* | xargs -P "$JOBS" -I{} sh -c \
  '"$0" -p "$1" --quiet --checks="-*,readability-identifier-naming" $2 --extra-arg=-w \
     "$(cat "{}")" > "{}.log" 2>/dev/null || true' "$TIDY" "$BUILD" "$CONFIG_ARG"

# The C names are exempt only where a .clang-tidy below the root says so (the C-ABI
# directories: those whose FunctionIgnoredRegexp names lode_ or umat_); there every function with such a name must have C language linkage. Each
# match in those directories (not in the headers they include, which clang-tidy checks) is
# written as a clang-tidy-style warning line, so it is counted with the others.
find "$ROOT" -path "$ROOT/build" -prune -o -name .clang-tidy -print | while read -r c; do
  d=$(dirname "$c")
  if [ "$d" != "$ROOT" ] && grep -q 'FunctionIgnoredRegexp.*\(lode_\|umat_\)' "$c"; then
    echo "$d/"
  fi
done > "$OUT/cabi_dirs"
if [ -s "$OUT/cabi_dirs" ]; then
  if [ -z "$QUERY" ]; then
    echo "check-naming: clang-query not found (apt-get install clang-tools)" >&2
    if [ "$STRICT" = 1 ]; then exit 77; fi
    exit 2
  fi
  grep -F -f "$OUT/cabi_dirs" "$OUT/files" > "$OUT/cabi_files" || true
  n=0
  while read -r f; do
    n=$((n + 1))
    "$QUERY" -p "$BUILD" --extra-arg=-w \
      -c 'set output diag' \
      -c 'match functionDecl(unless(cxxMethodDecl()), matchesName("::(lode_[a-z0-9_]+|umat_|vumat_)$"), unless(isExternC())).bind("f")' \
      "$f" 2>/dev/null |
      sed -n 's/^\(\/[^:]*:[0-9]*:[0-9]*\): note: "f" binds here$/\1: warning: function with a C-ABI name (lode_*, umat_, vumat_) that is not extern "C" [readability-identifier-naming]/p' \
      > "$OUT/q.$n" || true
    grep -F -f "$OUT/cabi_dirs" "$OUT/q.$n" > "$OUT/tu.q$n.log" || true
  done < "$OUT/cabi_files"
fi

cat "$OUT"/tu.*.log | /usr/bin/python3 -c '
import os, re, sys, collections
root, verbose, only, strict = sys.argv[1], sys.argv[2] == "1", sys.argv[3], sys.argv[4] == "1"
pat = re.compile(r"^(/[^:]+):(\d+):(\d+): warning: (.*) \[readability-identifier-naming\]$")
seen = {}
for line in sys.stdin:
    m = pat.match(line.rstrip("\n"))
    if not m:
        continue
    path = os.path.normpath(m.group(1))  # a header reached as a/../b is counted once
    if not path.startswith(root + "/"):
        continue
    rel = path[len(root) + 1:]
    if rel.startswith("build/"):
        continue
    if only and rel.split("/")[0] != only:
        continue
    seen[(rel, int(m.group(2)), int(m.group(3)))] = m.group(4)
per = collections.Counter(k[0].split("/")[0] for k in seen)
if verbose:
    for k in sorted(seen):
        print("%s:%d:%d: %s" % (k[0], k[1], k[2], seen[k]))
print("naming violations per module (readability-identifier-naming, .clang-tidy):")
for mod in (only,) if only else ("constitutive", "dem", "calibration", "sweep", "scene", "tools", "python", "tests", "bench"):
    print("  %-13s %6d" % (mod, per.get(mod, 0)))
print("  %-13s %6d" % ("total", sum(per.values())))
sys.exit(1 if strict and seen else 0)
' "$ROOT" "$VERBOSE" "$MODULE" "$STRICT"
