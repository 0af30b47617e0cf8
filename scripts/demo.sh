#!/usr/bin/env bash
# The main job: install what is needed, build, compile the default sample
# (samples/wheel0.shape) to every target, printing what was produced, and
# bake its intersection curves into out/<sample>.shobj with a JSON report
# (lang-spec/bake.md), printing the bake's summary. A model without CSG has
# nothing to bake. The script's exit status is the bake's: 3 when some parts
# of the curves could not be certified (they are listed), 1 on an error.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo > /dev/null
ninja -C build -j2 shapesc
sample="${1:-samples/wheel0.shape}"
stem="$(basename "$sample" .shape)"
summary="$(./build/compiler/shapesc build "$sample" -o out)"
echo "$summary"
if head -n 1 <<< "$summary" | grep -q ' 0 CSG pair(s)'; then
  echo "$sample has no CSG operation: nothing to bake"
  exit 0
fi
echo
echo "baking $sample (shapesc first compiles a bake program for it: some seconds):"
status=0
./build/compiler/shapesc bake "$sample" -o "out/$stem.shobj" --json "out/$stem.bake.json" || status=$?
if [ "$status" -eq 3 ]; then
  echo "demo: the bake left parts of the curves unresolved (listed above);" \
       "out/$stem.shobj holds the certified curves only"
fi
exit "$status"
