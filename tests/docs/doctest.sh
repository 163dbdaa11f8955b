#!/usr/bin/env bash
# The docs' examples, run: every indented line `$ build/fivebar ...` in
# README.md and docs/*.md is executed (from a scratch directory that sees
# the repository's scenarios/), and each indented line under it, up to the
# next blank line, must appear in its output (spaces collapsed). A command
# ending in `# exit N` must exit N, any other must exit 0. Then the numbers
# README.md quotes for the demo are checked against the demo's own run.
#   doctest.sh FIVEBAR REPO
set -u
fivebar=$1; repo=$2
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
ln -s "$repo/scenarios" "$work/scenarios"
cd "$work" || exit 1
squeeze() { tr -s ' ' | sed 's/^ //; s/ $//'; }
failed=0; ran=0

check_block() {  # file, line number, command, expected lines (newline-separated)
  local file=$1 at=$2 cmd=$3 expected=$4 want=0
  if [[ $cmd =~ \#\ exit\ ([0-9]+)$ ]]; then want=${BASH_REMATCH[1]}; cmd=${cmd%%#*}; fi
  local out got
  out=$(eval "${cmd/build\/fivebar/\"$fivebar\"}" 2>&1); got=$?
  ran=$((ran + 1))
  if [ "$got" -ne "$want" ]; then
    echo "$file:$at: '$cmd' exited $got, the docs say $want"; echo "$out" | head -5; failed=1; return
  fi
  local squeezed; squeezed=$(printf '%s\n' "$out" | squeeze)
  while IFS= read -r line; do
    [ -z "$line" ] && continue
    line=$(printf '%s\n' "$line" | squeeze)
    if ! grep -qF -- "$line" <<<"$squeezed"; then
      echo "$file:$at: '$cmd' does not print the line the docs show:"; echo "  docs: $line"; echo "  output:"; echo "$out" | head -20 | sed 's/^/    /'
      failed=1
    fi
  done <<<"$expected"
}

for file in "$repo"/README.md "$repo"/docs/*.md; do
  name=${file#"$repo"/}
  cmd=""; expected=""; at=0; n=0
  while IFS= read -r raw || [ -n "$raw" ]; do
    n=$((n + 1))
    if [[ $raw =~ ^\ \ \ \ \$\ (build/fivebar.*)$ ]]; then
      next=${BASH_REMATCH[1]}
      [ -n "$cmd" ] && check_block "$name" "$at" "$cmd" "$expected"
      cmd=$next; expected=""; at=$n
    elif [ -n "$cmd" ] && [[ $raw =~ ^\ \ \ \ (.*)$ ]]; then
      expected+="${BASH_REMATCH[1]}"$'\n'
    elif [ -n "$cmd" ]; then
      check_block "$name" "$at" "$cmd" "$expected"; cmd=""
    fi
  done <"$file"
  [ -n "$cmd" ] && check_block "$name" "$at" "$cmd" "$expected"
done

# README.md's account of the demo (scripts/demo runs `fivebar validate`)
demo=$("$fivebar" validate --out "$work/demo" 2>&1 | squeeze)
readme=$(squeeze <"$repo/README.md" | tr '\n' ' ' | squeeze)
for claim in "verdict (pass)|verdict pass " "at 0.012 s|settling time (|q - qd| < 0.001 rad for good) 0.012 s" "final error 0|final error max |q_i - qd_i| 0 rad"; do
  quoted=${claim%%|*}; printed=${claim#*|}
  if ! grep -qF -- "$quoted" <<<"$readme"; then echo "README.md no longer says '$quoted': update this test with it"; failed=1; fi
  if ! grep -qF -- "$printed" <<<"$demo"; then echo "README.md says '$quoted', the demo prints no '$printed'"; failed=1; fi
done
ran=$((ran + 1))

[ "$ran" -ge 3 ] || { echo "only $ran examples found: the parser missed the docs' blocks"; failed=1; }
[ "$failed" -eq 0 ] && echo "ok: $ran doc examples"
exit "$failed"
