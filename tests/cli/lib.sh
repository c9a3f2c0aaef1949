# Helpers for the CLI tests: each check prints what failed and exits non-zero.
fail() { echo "FAIL: $*" >&2; exit 1; }
# expect_error CODE PATTERN -- COMMAND...: the command exits with CODE and its stderr matches PATTERN.
expect_error() {
  local code="$1" pattern="$2"; shift 3
  local err rc
  err=$("$@" 2>&1 >/dev/null) && rc=0 || rc=$?
  [ "$rc" -eq "$code" ] || fail "'$*' exited $rc, expected $code; stderr: $err"
  echo "$err" | grep -Eq -- "$pattern" || fail "'$*': stderr does not match '$pattern': $err"
}
