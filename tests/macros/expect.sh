#!/usr/bin/env bash
# expect.sh RC PATTERN COMMAND...: runs COMMAND and passes only if it exits with
# status RC exactly (so a hang killed by `timeout` (124) or a JVM crash (134)
# never counts as the expected failure) and its output matches the extended
# regular expression PATTERN. EXPECT_ABSENT, if set, is a pattern the output
# must not match (a line the macro prints after the point where it must stop).
set -u
want_rc="$1"; pattern="$2"; shift 2
out="$("$@" 2>&1)"; rc=$?
printf '%s\n' "$out"
if [[ "$rc" != "$want_rc" ]]; then
  echo "expect.sh: exit status $rc, expected $want_rc" >&2
  exit 1
fi
if ! grep -Eq -- "$pattern" <<<"$out"; then
  echo "expect.sh: output does not match /$pattern/" >&2
  exit 1
fi
if [[ -n "${EXPECT_ABSENT:-}" ]] && grep -Eq -- "$EXPECT_ABSENT" <<<"$out"; then
  echo "expect.sh: output matches /$EXPECT_ABSENT/, which it must not" >&2
  exit 1
fi
echo "expect.sh: exit status $rc and /$pattern/ as expected"
