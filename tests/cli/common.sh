# Shared by the command-line tests: a scratch folder and assertions that count failures.
# Source it after setting `whirl`; end the test with `finish NAME`.
set -u
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
expect_code() {  # expect_code CODE DESCRIPTION -- command...
  local want=$1 what=$2; shift 3
  "$@" >"$work/out" 2>"$work/err"; local got=$?
  [ "$got" -eq "$want" ] || { fail "$what: exit $got, want $want"; cat "$work/out" "$work/err"; }
}
expect_text() {  # expect_text FILE TEXT DESCRIPTION
  grep -qF -- "$2" "$1" || { fail "$3: '$2' not in output"; cat "$1"; }
}
finish() {  # finish NAME
  if [ "$failures" -eq 0 ]; then echo "$1: all checks passed"; exit 0; fi
  echo "$1: $failures check(s) failed"; exit 1
}
