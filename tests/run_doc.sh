#!/bin/bash
# Runs every ```sh block of a page of docs/, in order, as one script (set -euo pipefail) in a
# scratch directory where build/ is the build tree and tools/, scenes/ the project's: the
# page's commands and its assertions stay true.   usage: tests/run_doc.sh PAGE.md BUILD_DIR
set -euo pipefail
page=$(realpath "$1") build=$(realpath "$2") root=$(realpath "$(dirname "$0")/..")
dir=$(mktemp -d "${TMPDIR:-/tmp}/ff_doc.XXXXXX")
trap 'rm -rf "$dir"' EXIT
ln -s "$build" "$dir/build" && ln -s "$root/tools" "$dir/tools" && ln -s "$root/scenes" "$dir/scenes"
{
  echo "set -euo pipefail"
  awk '/^```sh$/ {on = 1; next} /^```/ {on = 0} on' "$page"
} >"$dir/page.sh"
[[ $(grep -c . "$dir/page.sh") -gt 1 ]] || { echo "$page has no sh block" >&2; exit 1; }
cd "$dir" && MPLBACKEND=Agg bash page.sh
