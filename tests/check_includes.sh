#!/usr/bin/env bash
# Enforces docs/architecture.md's dependency rules over #include lines, also through the
# project's own headers (a server file that includes a common/spec header that includes a
# common/dem header reaches common/dem). Prints "file:line: rule: include (through chain)" for
# each offence and exits 1 if any. Usage: check_includes.sh [REPO_ROOT]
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

  # What each file reaches, following the project's own "..." includes recursively (paths from
  # the repo root, as the build's include path has it): "file<TAB>line<TAB>text<TAB>chain" for
  # every include line of the file itself (empty chain) and of every project header it reaches
  # (line = the file's own include that leads there; chain = the headers in between).
  local reach
  reach=$(printf '%s\n' "$includes" | awk -v FILES="$files" '
    BEGIN { n = split(FILES, fl, "\n"); for (k = 1; k <= n; k++) if (fl[k] != "") known[fl[k]] = 1 }
    {
      i1 = index($0, ":"); rest = substr($0, i1 + 1); i2 = index(rest, ":")
      f = substr($0, 1, i1 - 1); line = substr(rest, 1, i2 - 1); text = substr(rest, i2 + 1)
      sub(/^[[:space:]]+/, "", text)
      c = ++cnt[f]; itext[f, c] = text; iline[f, c] = line; itarget[f, c] = ""
      if (match(text, /"[^"]+"/)) {
        p = substr(text, RSTART + 1, RLENGTH - 2)
        if (p in known) itarget[f, c] = p
      }
    }
    END {
      for (f in known) {
        # Depth-first over reached headers; each header once per file (its first chain).
        delete seen; top = 0
        stack_file[++top] = f; stack_line[top] = ""; stack_chain[top] = ""; seen[f] = 1
        while (top > 0) {
          g = stack_file[top]; L = stack_line[top]; ch = stack_chain[top]; top--
          for (c = 1; c <= cnt[g]; c++) {
            first = (g == f) ? iline[g, c] : L
            print f "\t" first "\t" itext[g, c] "\t" ch
            t = itarget[g, c]
            if (t != "" && !(t in seen)) {
              seen[t] = 1
              stack_file[++top] = t; stack_line[top] = first
              stack_chain[top] = (ch == "" ? t : ch " -> " t)
            }
          }
        }
      }
    }')

  # rule FILE_REGEX INCLUDE_REGEX MESSAGE [EXEMPT_REGEX]: flag files matching FILE_REGEX (and not
  # EXEMPT_REGEX) that include, directly or through project headers, something matching
  # INCLUDE_REGEX. One line per file and rule: its own include line, and the chain if indirect.
  rule() {
    local file_re=$1 inc_re=$2 msg=$3 exempt=${4:-'^$'}
    printf '%s\n' "$reach" | awk -F '\t' -v fre="$file_re" -v ire="$inc_re" -v ex="$exempt" -v msg="$msg" '
      {
        f = $1; line = $2; text = $3; chain = $4
        if (f !~ fre || f ~ ex || (f in done)) next
        inc = text; sub(/^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]/, "", inc)
        if (inc !~ ("^(" ire ")")) next
        done[f] = 1
        print f ":" line ": " msg ": " text (chain == "" ? "" : " (through " chain ")")
      }' | sort
  }

  local out
  out=$(
    rule '.' 'hdf5\.h|H5[A-Za-z]*public\.h|H5Cpp\.h' \
      "hdf5.h only in common/h5/h5_handle.cpp" '^common/h5/h5_handle\.cpp$'
    rule '.' 'sqlite3\.h' "sqlite3.h only in server/store/sqlite*.cpp (and the fault tests' own reader)" \
      '^(server/store/sqlite[^/]*\.cpp|tests/faults/store_invariants\.cpp)$'
    rule '^common/dem/' 'nlohmann/|hdf5|H5|sqlite3|httplib|ceres/|glog/|common/(spec|fit|h5)/' \
      "common/dem includes only std, Eigen and common/util"
    rule '^common/util/' 'Eigen|nlohmann/|hdf5|H5|sqlite3|httplib|ceres/|common/(dem|spec|fit|h5)/' \
      "common/util includes only the standard library"
    rule '^common/fit/' 'common/(dem|h5|spec)/|nlohmann/|hdf5|sqlite3|httplib' \
      "common/fit sees points, not disks: std, Eigen, Ceres and common/util only"
    rule '^common/h5/' 'common/(spec|fit)/|nlohmann/|sqlite3|httplib|ceres/' \
      "common/h5 includes only HDF5 and common/dem value types"
    rule '^common/spec/' 'common/h5/|hdf5|sqlite3|httplib|server/|worker/' \
      "common/spec includes only nlohmann-json and common/{util,dem,fit}"
    rule '^server/' 'common/dem/|common/h5/' "server never reaches common/dem or common/h5"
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
  mkdir -p "$tmp"/common/{dem,h5,util,fit,spec} "$tmp"/server/store "$tmp"/worker "$tmp"/tests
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
  # Transitive: server -> server header -> common/spec header -> common/dem header.
  printf '#include <vector>\n' >"$tmp/common/dem/state.hpp"
  printf '#include <nlohmann/json.hpp>\n#include "common/dem/state.hpp"\n' >"$tmp/common/spec/spec.hpp"
  printf '#include "common/spec/spec.hpp"\n' >"$tmp/server/wrap.hpp"
  printf '#include <string>\n#include "server/wrap.hpp"\n' >"$tmp/server/routes.cpp"
  printf '#include "common/spec/spec.hpp"\n' >"$tmp/worker/spec_ok.cpp"             # allowed
  # hdf5.h in a header reaches every file that includes the header.
  printf '#include <hdf5.h>\n' >"$tmp/common/h5/leaky.hpp"
  printf '#include "common/h5/leaky.hpp"\n' >"$tmp/common/h5/user.hpp"
  local out expect status=0
  out=$(scan "$tmp")
  for expect in "common/h5/h5_layout.cpp:2:" "server/app.cpp:1:" "common/dem/run.cpp:1:" \
                "server/handlers.cpp:1:" "worker/bad.cpp:1:" "common/fit/fit.cpp:1:" \
                "server/routes.cpp:2: server never reaches common/dem or common/h5: #include \"common/dem/state.hpp\" (through server/wrap.hpp -> common/spec/spec.hpp)" \
                "server/wrap.hpp:1:" "common/h5/leaky.hpp:1:" \
                "common/h5/user.hpp:1: hdf5.h only in common/h5/h5_handle.cpp: #include <hdf5.h> (through common/h5/leaky.hpp)"; do
    grep -qF "$expect" <<<"$out" || { echo "check_includes self-test: missed $expect" >&2; status=1; }
  done
  for allowed in "common/h5/h5_handle.cpp" "server/store/sqlite.cpp" "worker/ok.cpp" "tests/ok.cpp" \
                 "worker/spec_ok.cpp" "common/spec/spec.hpp" "common/dem/state.hpp"; do
    grep -q "^$allowed:" <<<"$out" && { echo "check_includes self-test: flagged $allowed" >&2; status=1; }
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
