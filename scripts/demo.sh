#!/usr/bin/env bash
# The README's main job. Runs `icedrill demo` when that subcommand exists; until then it
# prints the seed paper's 30-run central composite design.
set -euo pipefail
bin=${1:-build/bin/icedrill}
if "$bin" demo --help >/dev/null 2>&1; then
  exec "$bin" demo -o demo-out
fi
exec "$bin" design ccd --factors examples/paper/factors.json --alpha rotatable --center 6
