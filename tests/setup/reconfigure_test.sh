#!/usr/bin/env bash
# ./run.sh then ./test.sh in the same build tree must configure exactly the
# tests that ./test.sh configures in a fresh tree: CMake keeps cached options
# across reconfigures, and run.sh's tree has the tests turned off (issue 14).
# Usage: reconfigure_test.sh SOURCE_DIR WORK_DIR
set -euo pipefail
src=$1 work=$2
rm -rf "$work"; mkdir -p "$work"
"$src/scripts/configure.sh" run  "$work/both"
[ ! -e "$work/both/CTestTestfile.cmake" ] || { echo "FAIL: run.sh's tree configures tests"; exit 1; }
"$src/scripts/configure.sh" test "$work/both"
"$src/scripts/configure.sh" test "$work/alone"

# What ctest would run: every add_test and gtest discovery include, paths
# made relative to the tree, and the options that select test sources.
tests_of() {
  (cd "$1" && find . -name CTestTestfile.cmake | sort | while read -r f; do
     { grep -hE "^(add_test|include)" "$f" || true; } | sed "s#$1#TREE#g"
   done
   grep -E '^VOLIO_[A-Z_]+:BOOL=' CMakeCache.txt | sort)
}
tests_of "$work/both"  > "$work/both.txt"
tests_of "$work/alone" > "$work/alone.txt"
if ! diff -u "$work/alone.txt" "$work/both.txt"; then
  echo "FAIL: after run.sh's configure, test.sh's configure differs from a fresh one (diff above)"; exit 1
fi
for want in 'volio_tests' 'volio_cli_tests' 'fuzz_replay_readers' 'install_consumer' \
            'VOLIO_BUILD_RENDER_TESTS:BOOL=ON' 'VOLIO_BUILD_CLI_TESTS:BOOL=ON' 'VOLIO_BUILD_TESTS:BOOL=ON'; do
  grep -q "$want" "$work/both.txt" || { echo "FAIL: the reconfigured tree lacks $want"; exit 1; }
done
echo "ok: run.sh then test.sh configures the full suite ($(grep -cE '^(add_test|include)' "$work/both.txt") test entries)"
rm -rf "$work"
