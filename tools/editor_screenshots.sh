#!/usr/bin/env bash
# Copies the bead editor's screenshots that the GUI test takes (tests/gui/editor.sh:
# a flagged bead selected, then split) into docs/images/, where docs/user-guide.md shows them.
#   tools/editor_screenshots.sh [BUILD_DIR]     (default build/; runs the GUI test first)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="$(realpath -m "${1:-$ROOT/build}")"
(cd "$BUILD" && ctest -R '^gui\.editor$' --output-on-failure)
SHOTS="$BUILD/tests/gui/editor"
for s in selected split; do
  [[ -f "$SHOTS/$s.png" ]] || { echo "editor_screenshots: $SHOTS/$s.png is missing" >&2; exit 1; }
  cp "$SHOTS/$s.png" "$ROOT/docs/images/editor_$s.png"
  echo "wrote docs/images/editor_$s.png"
done
