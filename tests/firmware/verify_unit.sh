#!/bin/sh
# SystemdUnitVerifies: `systemd-analyze verify` on the shipped unit, with its
# ExecStart pointed at this build's marca-fw (verify checks the binary exists).
# Usage: verify_unit.sh UNIT MARCA_FW SYSTEMD_ANALYZE
set -eu
unit=$1 fw=$2 analyze=$3
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
sed "s#^ExecStart=/usr/bin/marca-fw#ExecStart=$fw#" "$unit" > "$d/marca-fw.service"
grep -q "^ExecStart=$fw " "$d/marca-fw.service" || { echo "verify_unit.sh: no ExecStart=/usr/bin/marca-fw in $unit" >&2; exit 1; }
out=$("$analyze" verify "$d/marca-fw.service" 2>&1) || { echo "$out"; exit 1; }
# verify exits 0 on some warnings: any line about our unit is a failure.
if echo "$out" | grep -q "marca-fw.service"; then echo "$out"; exit 1; fi
echo "systemd-analyze verify: marca-fw.service ok"
