#!/usr/bin/env bash
# Runs a libFuzzer target once over every file in the given directories (seed corpus and
# regression inputs); fails when any input crashes or breaks an invariant.
# Usage: replay.sh TARGET DIR...
set -euo pipefail
target=$1
shift
files=()
for dir in "$@"; do
  [ -d "$dir" ] || continue
  while IFS= read -r -d '' f; do files+=("$f"); done < <(find "$dir" -type f ! -name '.*' -print0 | sort -z)
done
if [ ${#files[@]} -eq 0 ]; then
  echo "replay: no inputs for $target" >&2
  exit 1
fi
echo "replay: $(basename "$target") over ${#files[@]} inputs"
# -timeout: an input that hangs the decoder fails in 10 s instead of blocking the test.
exec "$target" -runs=1 -timeout=10 "${files[@]}"
