#!/usr/bin/env bash
# Quick start 1: install what is needed, build, run the demo on embedded defaults.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh" canyon
cd "$root"
exec "$root/build/tools/canyon" demo --out "$root/build/demo" "$@"
