#!/usr/bin/env bash
# The virtual chair in one command: the unchanged marca-fw drives `marca chair`
# (the ODE chair and its emulated CAN devices) over a SocketCAN interface.
# Installs what it needs, builds marca and marca-fw, and runs on vcan0 when the
# kernel has vcan (modprobe vcan), else inside user-mode Linux, whose kernel has.
#   bash toolchain/sitl.sh [--scenario FILE] [--config FILE] [--out DIR]
# Defaults: sim/scenarios/default.yaml, firmware/config/sitl-lab.yaml, out/sitl-<scenario>.
set -euo pipefail
cd "$(dirname "$0")/.."
SCENARIO=sim/scenarios/default.yaml
CONFIG=firmware/config/sitl-lab.yaml
OUT=""
while (($#)); do
  case $1 in
    --scenario) SCENARIO=${2:?--scenario needs a file}; shift 2 ;;
    --config) CONFIG=${2:?--config needs a file}; shift 2 ;;
    --out) OUT=${2:?--out needs a folder}; shift 2 ;;
    -h|--help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "sitl.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for f in "$SCENARIO" "$CONFIG"; do
  [[ -f $f ]] || { echo "sitl.sh: $f: no such file" >&2; exit 2; }
done
[[ -n $OUT ]] || OUT=out/sitl-$(basename "$SCENARIO" .yaml)
bash toolchain/setup.sh
cmake --preset default >/dev/null
cmake --build --preset default -j "$(nproc)" --target marca marca-fw
MARCA=$(readlink -f build/default/bin/marca)
FW=$(readlink -f build/default/bin/marca-fw)
mkdir -p "$OUT"
OUT=$(readlink -f "$OUT")
SCENARIO=$(readlink -f "$SCENARIO")
CONFIG=$(readlink -f "$CONFIG")
INNER=$(readlink -f toolchain/sitl-inner.sh)
if modprobe vcan 2>/dev/null && { ip link show vcan0 >/dev/null 2>&1 || ip link add dev vcan0 type vcan; } &&
   ip link set up vcan0 2>/dev/null; then
  echo "sitl.sh: running on this kernel's vcan0"
  sh "$INNER" "$MARCA" "$FW" "$SCENARIO" "$CONFIG" vcan0 "$OUT"
else
  echo "sitl.sh: this kernel has no vcan: running inside user-mode Linux (vcan0 classic CAN)"
  MARCA_UML_MEM=1024M sh tests/hal/can/uml/run_uml_tests.sh /bin/sh "$OUT/uml" 900 \
    "$INNER" "$MARCA" "$FW" "$SCENARIO" "$CONFIG" vcan0 "$OUT"
fi
echo "sitl.sh: the chair's report is in $OUT/chair (summary.json, trajectory.png, wheels.csv, bus.json);"
echo "         marca-fw's output in $OUT/fw.log, its ACL messages in $OUT/fw-acl.log"
