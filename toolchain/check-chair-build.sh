#!/usr/bin/env bash
# Checks that the chair build (CMake preset `chair`) is what goes onto the chair:
# no target of it links ODE or simulator code. Looks at three things, so that
# neither a static library nor a shared one slips through:
#   1. the build has no simulator target at all (marca_sim*, ODE);
#   2. the link line of every executable names no simulator library and no ODE;
#   3. the dynamic dependencies (ldd) of every executable name no libode.
# Usage: toolchain/check-chair-build.sh [BUILD_DIR]   (default build/chair)
# Exit 0 clean, 1 a violation (printed), 2 usage / build dir missing.
set -euo pipefail
BUILD=${1:-build/chair}
if [[ ${1:-} == -h || ${1:-} == --help ]]; then
  sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
if [[ ! -f $BUILD/build.ninja ]]; then
  echo "check-chair-build: $BUILD/build.ninja not found (cmake --preset chair first)" >&2
  exit 2
fi
bad=0
sim_targets=$(ninja -C "$BUILD" -t targets all 2>/dev/null | grep -oE '^[^:]*(marca_sim|libmarca_sim|marca-sim)[^:]*' | sort -u || true)
if [[ -n $sim_targets ]]; then
  echo "check-chair-build: FAIL: the chair build has simulator targets:" >&2
  echo "$sim_targets" | sed 's/^/  /' >&2
  bad=1
fi
exes=()
while IFS= read -r exe; do exes+=("$exe"); done < <(find "$BUILD/bin" -maxdepth 1 -type f -perm -u+x | sort)
if ((${#exes[@]} == 0)); then
  echo "check-chair-build: FAIL: no executables in $BUILD/bin (build it first)" >&2
  exit 1
fi
for exe in "${exes[@]}"; do
  name=$(basename "$exe")
  # The link edge of this executable in build.ninja and its inputs.
  line=$(awk -v t="bin/$name" '$1 == "build" && ($2 == t":" || $2 == t) {p=1} p {print} p && !/\$$/ {exit}' "$BUILD/build.ninja")
  if grep -qE 'libmarca_sim|marca_sim_|libode|-lode' <<<"$line"; then
    echo "check-chair-build: FAIL: $name links simulator code or ODE:" >&2
    grep -oE '[^ ]*(libmarca_sim|marca_sim_|libode|-lode)[^ ]*' <<<"$line" | sort -u | sed 's/^/  /' >&2
    bad=1
  fi
  if ldd "$exe" 2>/dev/null | grep -q 'libode'; then
    echo "check-chair-build: FAIL: $name depends on libode at run time:" >&2
    ldd "$exe" | grep libode | sed 's/^/  /' >&2
    bad=1
  fi
  echo "check-chair-build: $name: no ODE, no simulator code"
done
exit $bad
