#!/usr/bin/env bash
# Enforces docs/architecture.md's dependency rules by grep over #include lines; prints
# "file:line: rule" for each offence and exits 1 if any. Usage: check_includes.sh [REPO_ROOT]
# First checks itself on a scratch tree with known offences, so a broken pattern cannot pass.
set -uo pipefail

# scan ROOT: prints offences, returns 0 when clean.
scan() {
  local root=$1 bad=0
  cd "$root" || return 2
  # Source files of the project (not build trees, vendored JS or node_modules).
  local files
  files=$(find common server worker bench tests \
            \( -name 'build*' -o -name node_modules -o -name vendor \) -prune -o \
            -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.cc' \) -print 2>/dev/null |
          sort)
  [ -n "$files" ] || return 0

  # Every include line once, as "file:line:text" (one grep, not one per file and rule).
  local includes
  includes=$(printf '%s\n' "$files" | tr '\n' '\0' |
             xargs -0 grep -nHE '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]' 2>/dev/null)

  # rule FILE_REGEX INCLUDE_REGEX MESSAGE [EXEMPT_REGEX]: flag includes matching INCLUDE_REGEX in
  # files matching FILE_REGEX (and not EXEMPT_REGEX).
  rule() {
    local file_re=$1 inc_re=$2 msg=$3 exempt=${4:-'^$'}
    printf '%s\n' "$includes" | awk -v fre="$file_re" -v ire="$inc_re" -v ex="$exempt" -v msg="$msg" '
      {
        i1 = index($0, ":"); rest = substr($0, i1 + 1); i2 = index(rest, ":")
        f = substr($0, 1, i1 - 1); line = substr(rest, 1, i2 - 1); text = substr(rest, i2 + 1)
        if (f !~ fre || f ~ ex) next
        inc = text; sub(/^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]/, "", inc)
        if (inc ~ ("^(" ire ")")) { sub(/^[[:space:]]+/, "", text); print f ":" line ": " msg ": " text }
      }'
  }

  local out
  out=$(
    rule '.' 'hdf5\.h|H5[A-Za-z]*public\.h|H5Cpp\.h' \
      "hdf5.h only in common/h5/h5_handle.{hpp,cpp}" '^common/h5/h5_handle\.(hpp|cpp)$'
    rule '.' 'sqlite3\.h' "sqlite3.h only in server/store/sqlite* (and the fault tests' own reader)" \
      '^(server/store/sqlite[^/]*|tests/faults/store_invariants\.cpp)$'
    rule '^common/dem/' 'nlohmann/|hdf5|H5|sqlite3|httplib|ceres/|glog/|common/(spec|fit|h5)/' \
      "common/dem includes only std, Eigen and common/util"
    rule '^common/util/' 'Eigen|nlohmann/|hdf5|H5|sqlite3|httplib|ceres/|common/(dem|spec|fit|h5)/' \
      "common/util includes only the standard library"
    rule '^common/fit/' 'common/(dem|h5|spec)/|nlohmann/|hdf5|sqlite3|httplib' \
      "common/fit sees points, not disks: std, Eigen, Ceres and common/util only"
    rule '^common/h5/' 'common/(spec|fit)/|nlohmann/|sqlite3|httplib|ceres/' \
      "common/h5 includes only HDF5 and common/dem value types"
    rule '^server/' 'common/dem/|common/h5/' "server never includes common/dem or common/h5"
    rule '^(common|worker)/' 'server/' "common/ and worker/ never include server/"
    # Production = what the images ship (common, server, worker); bench/ may share test fixtures.
    rule '^(common|server|worker)/' 'tests/' "no production file includes tests/"
  )
  if [ -n "$out" ]; then
    echo "$out"
    bad=1
  fi
  return $bad
}

self_test() {
  local tmp
  tmp=$(mktemp -d) || return 2
  mkdir -p "$tmp"/common/{dem,h5,util,fit} "$tmp"/server/store "$tmp"/worker "$tmp"/tests
  printf '#include <hdf5.h>\n' >"$tmp/common/h5/h5_handle.cpp"           # allowed
  printf '#include <sqlite3.h>\n' >"$tmp/server/store/sqlite.cpp"          # allowed
  printf '#include "common/h5/h5_layout.hpp"\n' >"$tmp/worker/ok.cpp"       # allowed
  printf '#include <Eigen/Dense>\n#include "tests/x.hpp"\n' >"$tmp/tests/ok.cpp"  # tests may
  printf 'int x;\n  #  include <hdf5.h>\n' >"$tmp/common/h5/h5_layout.cpp"
  printf '#include <sqlite3.h>\n' >"$tmp/server/app.cpp"
  printf '#include <nlohmann/json.hpp>\n' >"$tmp/common/dem/run.cpp"
  printf '#include "common/dem/state.hpp"\n' >"$tmp/server/handlers.cpp"
  printf '#include "tests/support/x.hpp"\n' >"$tmp/worker/bad.cpp"
  printf '#include "common/dem/state.hpp"\n' >"$tmp/common/fit/fit.cpp"
  local out expect status=0
  out=$(scan "$tmp")
  for expect in "common/h5/h5_layout.cpp:2:" "server/app.cpp:1:" "common/dem/run.cpp:1:" \
                "server/handlers.cpp:1:" "worker/bad.cpp:1:" "common/fit/fit.cpp:1:"; do
    grep -qF "$expect" <<<"$out" || { echo "check_includes self-test: missed $expect" >&2; status=1; }
  done
  for allowed in "common/h5/h5_handle.cpp" "server/store/sqlite.cpp" "worker/ok.cpp" "tests/ok.cpp"; do
    grep -qF "$allowed:" <<<"$out" && { echo "check_includes self-test: flagged $allowed" >&2; status=1; }
  done
  rm -rf "$tmp"
  return $status
}

self_test || exit 2
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
if ! out=$(scan "$root"); then
  echo "$out" >&2
  echo "check_includes: $(echo "$out" | wc -l) forbidden include(s); see docs/architecture.md" >&2
  exit 1
fi
echo "check_includes: all include rules hold"
