#!/usr/bin/env bash
# expect_exit.sh CODE PATTERN -- COMMAND...
# Runs COMMAND and passes only if it exits with exactly CODE. When PATTERN is
# not empty, stderr must also be one line matching the extended regex
# PATTERN. A crash (signal, other code) or a multi-line dump fails the test.
set -u
want=$1; pattern=$2; shift 3
err=$("$@" 2>&1 >/dev/null); got=$?
if [ "$got" -ne "$want" ]; then
  echo "expected exit $want, got $got; stderr: $err"; exit 1
fi
if [ -n "$pattern" ]; then
  if [ "$(printf '%s\n' "$err" | wc -l)" -ne 1 ] || ! printf '%s' "$err" | grep -Eq -- "$pattern"; then
    echo "stderr is not one line matching /$pattern/: $err"; exit 1
  fi
fi
echo "ok: exit $got${err:+, $err}"
