#!/usr/bin/env bash
# clang-format over the project's C++ (the style is .clang-format). `--check` changes nothing and
# exits 1 listing the files that differ (run by the test suite); without it, formats in place.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-fix}
command -v clang-format >/dev/null || { echo "format: clang-format not installed (apt-get install clang-format)" >&2; exit 1; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' 2>/dev/null || find common server worker bench tests -name '*.[ch]pp')
if [ "$mode" = --check ]; then
  bad=0
  for f in "${files[@]}"; do
    if ! clang-format --style=file "$f" | cmp -s "$f" -; then echo "format: $f differs from .clang-format"; bad=1; fi
  done
  [ $bad = 0 ] && echo "format: ${#files[@]} files match .clang-format"
  exit $bad
fi
clang-format --style=file -i "${files[@]}"
