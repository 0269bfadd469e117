# Sourced by the CLI tests: fail MESSAGE, and
# expect CODE TEXT... -- COMMAND...: exit status CODE and every TEXT (grep -F) in stdout+stderr.
# The caller sets cli_name (its name in messages) and work (its scratch folder).
fail() {
  echo "$cli_name: FAIL: $*" >&2
  exit 1
}
expect() {
  local code=$1
  shift
  local texts=()
  while [[ $1 != -- ]]; do
    texts+=("$1")
    shift
  done
  shift
  set +e
  "$@" >"$work/out.log" 2>&1
  local got=$?
  set -e
  [[ $got -eq $code ]] || { cat "$work/out.log" >&2; fail "exit status $got, expected $code: $*"; }
  for t in "${texts[@]}"; do
    grep -qF -- "$t" "$work/out.log" || { cat "$work/out.log" >&2; fail "no '$t' in: $*"; }
  done
}
