#!/usr/bin/env bash
# Repeats ./dev's libusb check under `set -euo pipefail` against a fake `ldconfig` whose
# cache is long and lists libusb first: a `ldconfig -p | grep -q` check fails there now and
# then (grep exits, ldconfig dies of SIGPIPE). Prints "missing" for every wrong answer.
#   tests/cli/dev_libusb_check.sh [REPEATS]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
repeats="${1:-300}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
{
  printf '\tlibusb-1.0.so.0 (libc6,x86-64) => /lib/x86_64-linux-gnu/libusb-1.0.so.0\n'
  for i in $(seq 1 3000); do printf '\tlibfake%d.so (libc6,x86-64) => /lib/libfake%d.so\n' "$i" "$i"; done
} >"$tmp/with"
grep -v libusb "$tmp/with" >"$tmp/without"
mkdir "$tmp/bin"
printf '#!/bin/sh\ncat "$FAKE_LDCONFIG_CACHE"\n' >"$tmp/bin/ldconfig"
chmod +x "$tmp/bin/ldconfig"
export PATH="$tmp/bin:$PATH"
# shellcheck source=/dev/null
source "$here/dev"
export FAKE_LDCONFIG_CACHE="$tmp/with"
for _ in $(seq 1 "$repeats"); do has_libusb || echo missing; done
export FAKE_LDCONFIG_CACHE="$tmp/without"
if has_libusb; then echo "found without libusb"; fi
echo "checked $repeats times"
