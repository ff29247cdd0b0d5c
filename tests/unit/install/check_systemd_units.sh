#!/bin/sh
# check_systemd_units.sh BUILD_DIR SBINDIR UNIT_DIR: `cmake --install --component daemon` into a temporary
# DESTDIR, checks every installed file, then `systemd-analyze verify` on the installed units (any output fails)
# and `systemd-analyze security --offline=yes` (exposure must be <= 3.0). verify insists that ExecStart's
# binary exists at its real path, so both run in a private mount namespace where the DESTDIR's sbin directory is
# bind-mounted over SBINDIR: the exact installed unit is checked against the exact installed binary, and the
# host's /usr is never written. Exit 77 = skipped.
#   check_systemd_units.sh --expect-verify-output UNIT: succeed only if verify complains about UNIT (self-test).
set -eu
command -v systemd-analyze >/dev/null || { echo "SKIP: systemd-analyze is missing (Debian's systemd package)"; exit 77; }

if [ "${1-}" = --expect-verify-output ]; then
  out=$(systemd-analyze verify "$2" 2>&1 || true)
  if [ -n "$out" ]; then echo "verify's output (expected):"; echo "$out"; exit 0; fi
  echo "FAIL: systemd-analyze verify printed nothing for $2"; exit 1
fi

build=$1 sbindir=$2 unitdir=$3
dest=$(mktemp -d /tmp/graspd-install-XXXXXX)
trap 'rm -rf "$dest"' EXIT
DESTDIR=$dest cmake --install "$build" --component daemon > "$dest.log" 2>&1 || { cat "$dest.log"; exit 1; }
rm -f "$dest.log"

failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
for f in "$sbindir/graspd" "$unitdir/graspd.service" "$unitdir/graspd.socket"; do
  [ -e "$dest$f" ] || fail "not installed: $f"
done
[ -x "$dest$sbindir/graspd" ] || fail "$sbindir/graspd is not executable"
find "$dest" -name 99-graspd.rules | grep -q . || fail "udev rules not installed"
find "$dest" -path '*sysusers.d/graspd.conf' | grep -q . || fail "sysusers.d/graspd.conf not installed"
find "$dest" -name graspd.toml.example | grep -q . || fail "example configuration not installed"
grep -q "^ExecStart=$sbindir/graspd " "$dest$unitdir/graspd.service" || fail "ExecStart does not name $sbindir/graspd"
# A memory bound, so that a runaway graspd is stopped by its own cgroup rather than by the host's OOM killer.
for key in MemoryHigh MemoryMax; do
  grep -q "^$key=[0-9]" "$dest$unitdir/graspd.service" || fail "graspd.service sets no $key="
done
# A prefix given at install time (cmake --install --prefix) must reach ExecStart too, not only the binary.
other=/opt/graspd-prefix-test
DESTDIR=$dest/other cmake --install "$build" --component daemon --prefix "$other" > "$dest.log" 2>&1 || { cat "$dest.log"; exit 1; }
rm -f "$dest.log"
installed=$(find "$dest/other$other" -path '*bin/graspd' | head -1)
[ -n "$installed" ] || fail "--prefix $other: graspd not installed under it"
unit=$(find "$dest/other" -name graspd.service | head -1)
grep -q "^ExecStart=${installed#"$dest/other"} " "$unit" ||
  fail "--prefix $other: ExecStart does not name ${installed#"$dest/other"}: $(grep ^ExecStart "$unit")"
rm -rf "$dest/other"
[ $failures = 0 ] || exit 1

[ -d "$sbindir" ] || { echo "SKIP: $sbindir does not exist on this host to mount over"; exit 77; }
unshare -m true 2>/dev/null || { echo "SKIP: cannot make a mount namespace here"; exit 77; }
svc=$dest$unitdir/graspd.service
sock=$dest$unitdir/graspd.socket
verify=$(unshare -m --propagation private sh -c \
  'mount --bind "$1" "$2" && systemd-analyze verify "$3" "$4" 2>&1; echo "rc=$?"' sh "$dest$sbindir" "$sbindir" "$svc" "$sock")
if [ "$verify" != "rc=0" ]; then fail "systemd-analyze verify:"; echo "$verify"; fi

security=$(systemd-analyze security --offline=yes "$svc" 2>&1 || true)
exposure=$(echo "$security" | sed -n 's/.*Overall exposure level for graspd.service: \([0-9.]*\).*/\1/p')
if [ -z "$exposure" ]; then
  fail "no exposure level in systemd-analyze security's output:"; echo "$security" | tail -5
elif ! awk -v e="$exposure" 'BEGIN { exit !(e <= 3.0) }'; then
  fail "exposure $exposure > 3.0:"; echo "$security" | grep '✗'
else
  echo "systemd-analyze security --offline=yes: exposure $exposure (limit 3.0)"
fi
[ $failures = 0 ] || exit 1
echo "systemd units: installed, verify printed nothing, exposure $exposure"
