#!/bin/sh
# The SITL run itself (toolchain/sitl.sh calls it, on the host or inside
# user-mode Linux): `marca chair` on IFACE, then marca-fw driving it with
# CONFIG, until the chair's mission ends; then marca-fw gets SIGTERM.
# Usage: sitl-inner.sh MARCA MARCA_FW SCENARIO CONFIG IFACE OUT_DIR
set -u
MARCA=$1; FW=$2; SCENARIO=$3; CONFIG=$4; IFACE=$5; OUT=$6
mkdir -p "$OUT"
"$MARCA" chair --iface "$IFACE" --scenario "$SCENARIO" --out "$OUT/chair" > "$OUT/chair.log" 2>&1 &
chair=$!
sleep 1
"$FW" --iface "$IFACE" --config "$CONFIG" --acl-log "$OUT/fw-acl.log" > "$OUT/fw.log" 2>&1 &
fw=$!
echo "sitl: marca chair (pid $chair) and marca-fw (pid $fw) on $IFACE; logs in $OUT"
wait $chair
chair_rc=$?
kill -TERM $fw 2>/dev/null
wait $fw
fw_rc=$?
echo "sitl: marca chair exit $chair_rc, marca-fw exit $fw_rc"
[ "$chair_rc" = 0 ] && [ "$fw_rc" = 0 ]
