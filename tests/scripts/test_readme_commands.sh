#!/usr/bin/env bash
# The README's two set-up commands as .ci/run extracts and runs them: exactly two, the demo first and
# the test command second, both existing scripts; and the guard that fails a test command that ran no
# tests, checked on ctest's own outputs (including the "No tests were found!!!" of issue 13).
set -uo pipefail
root=${1:?usage: test_readme_commands.sh REPO_ROOT}
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }

mapfile -t cmds < <(bash "$root/scripts/readme_commands.sh" "$root/README.md")
check "README holds exactly two set-up commands (found ${#cmds[@]})" '[ "${#cmds[@]}" = 2 ]'
check "the first is the demo: ${cmds[0]:-}" '[ "${cmds[0]:-}" = "bash scripts/demo.sh" ]'
check "the second is the test command: ${cmds[1]:-}" '[ "${cmds[1]:-}" = "bash scripts/test.sh" ]'
for c in "${cmds[@]}"; do
  script=${c#bash }
  check "$script exists" '[ -f "$root/$script" ]'
done
check ".ci/run runs the README's commands" 'grep -q "scripts/readme_commands.sh" "$root/.ci/run"'

# The extractor sees a third command if someone adds one (so the count check can fail).
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
sed '/^bash scripts\/test.sh/a bash scripts/extra.sh   # a third' "$root/README.md" >"$tmp/README.md"
n=$(bash "$root/scripts/readme_commands.sh" "$tmp/README.md" | wc -l)
check "a third command in the block is seen (found $n)" '[ "$n" = 3 ]'

count() { printf '%s\n' "$1" | bash "$root/scripts/count_ctest_run.sh"; }
check "ctest's 'No tests were found' counts as a failure" '! count "No tests were found!!!" >/dev/null'
check "an empty log counts as a failure" '! count "" >/dev/null'
check "zero tests counts as a failure" '! count "100% tests passed, 0 tests failed out of 0" >/dev/null'
check "a real summary gives its count" '[ "$(count "Total Test time
100% tests passed, 0 tests failed out of 329")" = 329 ]'
# .ci/run's own control flow, on a scratch copy whose "README commands" are stand-ins: a demo that
# leaves a pid file of a live process and one of a process already gone, then a test command that ran tests (exit 0, processes
# stopped) or none (exit 1). The first version failed here: its stop-on-exit ran twice and the
# second kill of a gone process ended the run with status 1.
sim=$tmp/ci && mkdir -p "$sim/.ci" "$sim/scripts"
cp "$root/.ci/run" "$sim/.ci/run"; cp "$root/scripts/count_ctest_run.sh" "$sim/scripts/"
cat >"$sim/scripts/readme_commands.sh" <<'CMDS'
echo 'mkdir -p "$SHEARJAM_DATA"; sleep 120 & echo $! > "$SHEARJAM_DATA/server.pid"; sleep 0 & p=$!; wait $p; echo $p > "$SHEARJAM_DATA/worker1.pid"'
echo 'echo "100% tests passed, 0 tests failed out of 7"'
CMDS
(cd "$sim" && SHEARJAM_CI_PORT=1 bash .ci/run >"$tmp/ci-ok.log" 2>&1); rc=$?
check ".ci/run exits 0 when the test command ran tests (rc $rc)" '[ $rc = 0 ]'
check ".ci/run reports the count" 'grep -q "ran 7 ctest tests" "$tmp/ci-ok.log"'
check ".ci/run stopped the demo's processes" '[ -z "$(ls "$sim"/ci-demo-data/*.pid 2>/dev/null)" ]'
cat >"$sim/scripts/readme_commands.sh" <<'CMDS'
echo 'true'
echo 'echo "No tests were found!!!"'
CMDS
(cd "$sim" && bash .ci/run >"$tmp/ci-none.log" 2>&1); rc=$?
check ".ci/run fails when the test command ran no tests (rc $rc)" '[ $rc != 0 ]'
exit $fail
