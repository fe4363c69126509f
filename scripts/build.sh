#!/usr/bin/env bash
# scripts/build.sh DIR [cmake args...]: configure and build hexapose into DIR with two
# parallel jobs (the CI machine has two cores).
set -euo pipefail
dir=$1; shift
root=$(cd "$(dirname "$0")/.." && pwd)
cmake -S "$root" -B "$dir" -G Ninja "$@" >/dev/null
cmake --build "$dir" -j 2
