#!/usr/bin/env bash
# Static checks of the shipped systemd files: `systemd-analyze verify` must be silent,
# `systemd-analyze security --offline=true` must score an exposure of at most 2.0, the
# sysusers file must create the user, and the unit must keep the rules of docs/architecture.md.
# Usage: check_unit.sh SOURCE_DIR YAWSCAND_BINARY
set -euo pipefail
src=$1
daemon=$2
unit_src="$src/systemd/yawscand.service"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# verify needs ExecStart to exist: point it at the built binary.
sed "s|/usr/bin/yawscand|$daemon|" "$unit_src" > "$work/yawscand.service"

out=$(systemd-analyze verify "$work/yawscand.service" 2>&1) || fail "systemd-analyze verify failed: $out"
# Only messages about this unit count (verify may mention the host's own units).
mine=$(printf '%s\n' "$out" | grep -F "yawscand.service" || true)
[ -z "$mine" ] || fail "systemd-analyze verify complained: $mine"
echo "verify: clean"

report=$(systemd-analyze security --offline=true "$work/yawscand.service" 2>&1 || true)
score=$(printf '%s\n' "$report" | sed -n 's/.*Overall exposure level for yawscand.service: \([0-9.]*\).*/\1/p')
[ -n "$score" ] || fail "no exposure score in: $report"
awk -v s="$score" 'BEGIN { exit !(s <= 2.0) }' || fail "exposure $score > 2.0"
echo "security: exposure $score (limit 2.0)"

# Rules: notify + watchdog, real-time rights, and never the settings that break RT, serial or CAN.
for want in 'Type=notify' 'WatchdogSec=' 'Restart=on-failure' 'User=yawscan' 'LimitRTPRIO=' \
            'LimitMEMLOCK=infinity' 'ProtectSystem=strict' 'NoNewPrivileges=yes' 'DevicePolicy=closed'; do
  grep -q "^$want" "$unit_src" || fail "missing $want"
done
grep -q '^RestrictAddressFamilies=.*AF_CAN' "$unit_src" || fail "AF_CAN must be allowed"
for never in 'RestrictRealtime=yes' 'PrivateDevices=yes' 'PrivateNetwork=yes'; do
  ! grep -q "^$never" "$unit_src" || fail "$never breaks the daemon"
done
echo "rules: ok"

mkdir -p "$work/root/etc"
systemd-sysusers --root="$work/root" "$src/systemd/yawscand.sysusers" > /dev/null 2>&1 || fail "sysusers"
grep -q '^yawscan:' "$work/root/etc/passwd" || fail "sysusers did not create the yawscan user"
grep -q '^dialout:.*yawscan' "$work/root/etc/group" || fail "yawscan is not in dialout"
echo "sysusers: ok"
