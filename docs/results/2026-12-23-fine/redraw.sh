#!/usr/bin/env bash
# Prints this folder's tables (first, stable and held walks; evaluated vx at equal samples) and redraws its
# tasks_curves.png beside the 2.2 baselines: ../2026-12-21-tasks/redraw.sh on this folder.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
export BIN="${BIN:-$ROOT/.venv/bin}"
bash "$HERE/../2026-12-21-tasks/redraw.sh" "$HERE"
