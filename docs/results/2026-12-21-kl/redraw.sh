#!/usr/bin/env bash
# Prints this folder's table from the committed files (../2026-12-21-targets/walks.py: first, stable and held
# walks) beside the baseline's (the KL target 0.03 runs with the hops term, ../2026-12-21-targets/), and redraws
# kl_curves.png (curves.py); the 1.2 and 2.2 runs' evaluated vx at equal samples (../2026-12-21-clock/table.py).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
PY="${BIN:-.venv/bin}/python"
"$PY" "$HERE/../2026-12-21-targets/walks.py" "$HERE"
echo; "$PY" "$HERE/../2026-12-21-targets/walks.py" "$HERE/../2026-12-21-targets" | grep -E '^\|(---| run | t23_toward_hops)'
echo; "$PY" "$HERE/../2026-12-21-clock/table.py" "$HERE" | sed '/^$/,$d' | grep -E '^\|(---| run | t12| t22)'
echo; "$PY" "$HERE/curves.py" && echo "wrote $HERE/kl_curves.png"
