#!/usr/bin/env bash
# The main job: install what is needed, build, compile the default sample
# (samples/wheel0.shape) to every target, printing what was produced, and
# bake its intersection curves into out/<sample>.shobj with a JSON report
# (lang-spec/bake.md), printing the bake's summary (the curves, then the
# trimmed patch domains); then render it headless into out/<sample>.png from
# that object (lang-spec/render.md): its patches trimmed by the curves, the
# curve points computed by the run-time Newton evaluator. A model without CSG
# has nothing to bake and is rendered directly. The script's exit status is
# the bake's: 3 when some parts of the curves could not be certified or the
# object could not be trimmed (they are listed; nothing is rendered then), 1
# on an error.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo > /dev/null
ninja -C build -j2 shapesc
sample="${1:-samples/wheel0.shape}"
stem="$(basename "$sample" .shape)"
summary="$(./build/compiler/shapesc build "$sample" -o out)"
echo "$summary"
render() {
  echo
  echo "rendering $1 headless (OSMesa) into out/$(basename "$1" .shape).png:"
  ./build/compiler/shapesc render "$@" -o "out/$(basename "$1" .shape).png"
}
if head -n 1 <<< "$summary" | grep -q ' 0 CSG pair(s)'; then
  echo "$sample has no CSG operation: nothing to bake"
  render "$sample"
  exit 0
fi
echo
echo "baking $sample (shapesc first compiles a bake program for it: some seconds):"
status=0
./build/compiler/shapesc bake "$sample" -o "out/$stem.shobj" --json "out/$stem.bake.json" || status=$?
if [ "$status" -eq 3 ]; then
  echo "demo: the bake left parts of the curves unresolved or the object untrimmed (listed" \
       "above); out/$stem.shobj holds the certified curves only, and nothing is rendered"
  exit "$status"
fi
if [ "$status" -ne 0 ]; then exit "$status"; fi
render "$sample" --shobj "out/$stem.shobj"
exit 0
