#!/bin/sh
# The SITL run itself (toolchain/sitl.sh calls it, on the host or inside
# user-mode Linux): `marca chair` on IFACE, then marca-fw driving it with
# CONFIG, until the chair's mission ends; then marca-fw gets SIGTERM.
# Usage: sitl-inner.sh MARCA MARCA_FW SCENARIO CONFIG IFACE OUT_DIR
set -u
MARCA=$1; FW=$2; SCENARIO=$3; CONFIG=$4; IFACE=$5; OUT=$6
mkdir -p "$OUT"
# As in the SITL tests: the chair's 1 ms steps (standing in for hardware) at
# SCHED_FIFO 30 above marca-fw's loop at SCHED_FIFO 20, where this user may
# (root, or CAP_SYS_NICE); else both at normal priority.
CHAIR_RT=""
FW_RT=""
if chrt -f 30 true 2>/dev/null; then CHAIR_RT="chrt -f 30"; FW_RT="--priority 20"; fi
# --linger: the chair stays on the bus a few seconds after the mission ends, so
# marca-fw is stopped first and ends with its drives quick-stopped by itself.
$CHAIR_RT "$MARCA" chair --iface "$IFACE" --scenario "$SCENARIO" --out "$OUT/chair" --linger 5 > "$OUT/chair.log" 2>&1 &
chair=$!
sleep 1
mkdir -p "$OUT/state"
"$FW" --iface "$IFACE" $FW_RT --config "$CONFIG" --state-dir "$OUT/state" --acl-log "$OUT/fw-acl.log" > "$OUT/fw.log" 2>&1 &
fw=$!
echo "sitl: marca chair (pid $chair) and marca-fw (pid $fw) on $IFACE; logs in $OUT"
while kill -0 $chair 2>/dev/null && ! grep -q "the world runs on for" "$OUT/chair.log"; do sleep 0.5; done
kill -TERM $fw 2>/dev/null
wait $fw
fw_rc=$?
wait $chair
chair_rc=$?
echo "sitl: marca chair exit $chair_rc, marca-fw exit $fw_rc"
[ "$chair_rc" = 0 ] && [ "$fw_rc" = 0 ]
