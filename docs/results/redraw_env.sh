# Sourced by a results folder's redraw.sh (`source "$(dirname "$0")/../redraw_env.sh"`): sets HERE (that folder),
# ROOT (the repository), BIN (the project's .venv/bin, or $BIN if set) and BOX (../2026-12-23-box, compare.py's
# folder), stops at the first error, and changes to ROOT.
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[1]}")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
BIN="${BIN:-$ROOT/.venv/bin}"
BOX="$ROOT/docs/results/2026-12-23-box"
cd "$ROOT"
