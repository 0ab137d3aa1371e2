#!/usr/bin/env bash
# Promotes reviewed actual images to goldens: tests/golden/update.sh [NAME...]
# (no names: every *.actual.png of the last test run). Look at each image before promoting it.
set -euo pipefail
cd "$(dirname "$0")/../.."
scratch=${LAPAR_BUILD_DIR:-build}/test-scratch/golden
[ -d "$scratch" ] || { echo "no test output in $scratch: run ./run test first" >&2; exit 1; }
if [ $# -eq 0 ]; then
  set -- $(cd "$scratch" && ls *.actual.png 2>/dev/null | sed 's/\.actual\.png$//')
fi
for name in "$@"; do
  src="$scratch/$name.actual.png"
  [ -f "$src" ] || { echo "missing $src" >&2; exit 1; }
  cp "$src" "tests/golden/$name.png"
  echo "updated tests/golden/$name.png"
done
