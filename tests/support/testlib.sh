# The shell tests' common part: source it after setting `forage` and `repo`.
# It makes a temporary directory $work (removed on exit), counts checks, and `finish`
# prints the closing line "N passed, M failed" and sets the exit status.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
check() {  # check NAME CONDITION...: counts CONDITION's success, names it on failure
  local name=$1
  shift
  if "$@"; then passed=$((passed + 1)); else echo "FAIL: $name"; failed=$((failed + 1)); fi
}
finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
}
