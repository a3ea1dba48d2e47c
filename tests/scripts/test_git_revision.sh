#!/bin/bash
# common/util/git_revision.cmake against a scratch repository: the header names HEAD, gains
# "-dirty" while a tracked file differs, follows a new commit, says "unknown" outside git, and is
# not rewritten when nothing changed (so its includers do not recompile at every build).
# usage: test_git_revision.sh SOURCE_DIR
set -euo pipefail
script="$1/common/util/git_revision.cmake"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
repo="$work/repo" out="$work/build_revision.hpp"
fail() { echo "FAIL: $*"; exit 1; }
revision() { cmake -DSRC="$1" -DOUT="$out" -P "$script" && sed -n 's/.*kGitRevision = "\(.*\)";/\1/p' "$out"; }

mkdir "$repo"
git -C "$repo" init -q
git -C "$repo" -c user.name=t -c user.email=t@t commit -q --allow-empty -m one
printf 'a\n' > "$repo/f"
git -C "$repo" add f
git -C "$repo" -c user.name=t -c user.email=t@t commit -q -m two
head=$(git -C "$repo" rev-parse HEAD)
[ "$(revision "$repo")" = "$head" ] || fail "clean tree: want $head, got $(revision "$repo")"

before=$(stat -c %Y.%s "$out"); ino=$(stat -c %i "$out")
sleep 1.1
revision "$repo" > /dev/null
[ "$(stat -c %Y.%s "$out")" = "$before" ] && [ "$(stat -c %i "$out")" = "$ino" ] ||
  fail "unchanged revision rewrote the header"

printf 'b\n' > "$repo/f"
[ "$(revision "$repo")" = "$head-dirty" ] || fail "edited tracked file: want $head-dirty"

git -C "$repo" -c user.name=t -c user.email=t@t commit -q -am three
head3=$(git -C "$repo" rev-parse HEAD)
[ "$head3" != "$head" ] || fail "scratch repo did not move"
[ "$(revision "$repo")" = "$head3" ] || fail "new commit: want $head3, got $(revision "$repo")"

mkdir "$work/plain"
[ "$(revision "$work/plain")" = "unknown" ] || fail "outside git: want unknown"
grep -q 'namespace sj::build' "$out" || fail "header lost its namespace"
echo "git_revision.cmake: ok"
