#!/bin/bash
# ci/communication.sh runs the communication study from the one commit it is given: it
# refuses no commit, a name or short hash, an unknown one, one without the plan, suites
# that differ from that commit's and a binary that is not a clean build of it
# (ci/build_commit.sh); otherwise it runs the estimate, channel.toml alone, then limits and
# sparse, under --root results. A fake forage stands in for the build.
# Usage: communication_study_test.sh SOURCE_DIR
set -u
src=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
check() { if "$@"; then pass=$((pass + 1)); else echo "FAILED: line ${BASH_LINENO[0]}: $*"; fail=$((fail + 1)); fi; }

repo=$tmp/repo
mkdir -p "$repo/ci" && cp "$src/ci/communication.sh" "$src/ci/build_commit.sh" "$repo/ci/"
g() { git -C "$repo" -c user.name=t -c user.email=t@t "$@"; }
g init -q && g add . && g commit -q -m "before the plan"
before=$(g rev-parse HEAD)
mkdir -p "$repo/suites" && cp -r "$src/suites/communication" "$repo/suites/"
g add . && g commit -q -m "the plan"
planned=$(g rev-parse HEAD)

run() { out=$(cd "$repo" && bash ci/communication.sh "$tmp/build" 2 "$@" 2>&1); rc=$?; }
run ""
check [ $rc -eq 2 ]; check grep -q "COMMUNICATION_COMMIT is not set" <<< "$out"
for name in HEAD "${planned:0:10}"; do  # names that can come to mean another commit
  run "$name"
  check [ $rc -eq 2 ]; check grep -q "COMMUNICATION_COMMIT is '$name', not a full" <<< "$out"
done
run 0123456789abcdef0123456789abcdef01234567
check [ $rc -eq 2 ]; check grep -q "0123456789abcdef0123456789abcdef01234567 is no commit" <<< "$out"
run "$before"
check [ $rc -eq 2 ]; check grep -q "does not contain the plan's commit $planned" <<< "$out"
echo "# edited" >> "$repo/suites/communication/limits.toml"
run "$planned"
check [ $rc -eq 2 ]; check grep -q "suites/communication differs between $planned and this tree" <<< "$out"
g checkout -q -- suites
check [ ! -e "$tmp/build" ]  # nothing was built for a refused commit

# The built binary, faked: it logs its arguments; its version line is $VERSION's.
fake=$tmp/build/communication-$planned/build/forage
mkdir -p "$(dirname "$fake")"
printf '#!/bin/bash\necho "$*" >> %s/calls\n[ "$1" = --version ] && { echo "forage 0.2.0 ($VERSION)"; exit ${FAIL:-0}; }\n[ "$1" = list ] && printf "a cell\\nestimated compute: 1 s\\n"\nexit 0\n' "$tmp" > "$fake"
chmod +x "$fake"
for version in "$planned-dirty" unknown "$before"; do  # not a clean build of the commit
  VERSION=$version run "$planned"
  check [ $rc -eq 2 ]; check grep -q "is 'forage 0.2.0 ($version)', not a clean build of $planned" <<< "$out"
done
FAIL=1 VERSION=$planned run "$planned"
check [ $rc -eq 2 ]; check grep -q "forage --version failed" <<< "$out"
check [ "$(grep -cv -- --version "$tmp/calls")" -eq 0 ]  # no run with any of those binaries
rm "$tmp/calls"
VERSION=$planned run "$planned"
check [ $rc -eq 0 ]
check grep -q "== communication: estimated compute: 1 s" <<< "$out"
s=$tmp/build/communication-$planned/suites/communication
mapfile -t calls < <(grep -v -- --version "$tmp/calls")
check [ "${#calls[@]}" -eq 3 ]
check [ "${calls[0]:-}" = "list $s/channel.toml $s/limits.toml $s/sparse.toml --jobs 2" ]
check [ "${calls[1]:-}" = "run $s/channel.toml --root results --jobs 2" ]
check [ "${calls[2]:-}" = "run $s/limits.toml $s/sparse.toml --root results --jobs 2" ]

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
