#!/usr/bin/env bash
# Prints this folder's tables from the committed files (../2026-12-21-targets/walks.py: first, stable and held
# walks; ../2026-12-21-clock/table.py: evaluated vx at equal samples), redraws tasks_curves.png
# (../2026-12-21-tasks/curves.py) and, for each command-box run under box*/, prints its map's gains and redraws
# its three figures from its JSON (bench/bench_box.py --redraw).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
PY="${BIN:-$ROOT/.venv/bin}/python"
"$PY" "$HERE/../2026-12-21-targets/walks.py" "$HERE"
echo; "$PY" "$HERE/../2026-12-21-clock/table.py" "$HERE" | sed '/^$/,$d'
echo; "$PY" "$HERE/../2026-12-21-tasks/curves.py" "$HERE" && echo "wrote $HERE/tasks_curves.png"
for j in "$HERE"/box*/box.json; do
    echo; (cd "$ROOT" && "$PY" bench/bench_box.py --redraw "$j" --plot-dir "$(dirname "$j")")
done
