#!/usr/bin/env bash
# clang-format over the project's C++ (the style is .clang-format). `--check` changes nothing and
# exits 1 listing the files that differ (the format_check test); without it, formats in place.
# scripts/format-backlog.txt lists the files written before .clang-format existed: the check skips
# them until they are formatted (format them when you next edit them and delete their line), so
# every new file and every formatted one is held to the style. `--check-all` ignores the backlog.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-fix}
command -v clang-format >/dev/null || { echo "format: clang-format not installed (apt-get install clang-format)" >&2; exit 1; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' 2>/dev/null || find common server worker bench tests -name '*.[ch]pp')
if [ "$mode" = --check ] || [ "$mode" = --check-all ]; then
  bad=0 skipped=0
  for f in "${files[@]}"; do
    if [ "$mode" = --check ] && grep -qxF "$f" scripts/format-backlog.txt; then skipped=$((skipped + 1)); continue; fi
    if ! clang-format --style=file "$f" | cmp -s "$f" -; then echo "format: $f differs from .clang-format"; bad=1; fi
  done
  [ $bad = 0 ] && echo "format: $((${#files[@]} - skipped)) files match .clang-format ($skipped in the backlog)"
  exit $bad
fi
clang-format --style=file -i "${files[@]}"
