#!/bin/sh
# Runs a gtest binary inside user-mode Linux with real kernel CAN (vcan), since
# the build host's kernel may have no CAN at all. ctest calls this (test
# SocketCanUml); it can also be run by hand:
#   tests/hal/can/uml/run_uml_tests.sh GTEST_BINARY WORK_DIR [TIMEOUT_S] [gtest args...]
#
# How it works: UML boots with the host's / as its root (hostfs), so the binary
# built on the host runs unchanged inside. This script, re-entered as UML's
# init (--inside), loads the CAN modules from the user-mode-linux package,
# creates the interfaces, runs the binary and writes "rc=N" to WORK_DIR/result.
# The host side trusts only that file: UML's own exit status does not carry
# the guest's result.
#
# What was needed to make UML work here (Debian 12, user-mode-linux 6.1):
#  - TMPDIR: UML backs guest RAM with a file it mmaps (PROT_EXEC) in $TMPDIR;
#    /dev/shm is used when writable and not noexec, else WORK_DIR/tmp (never
#    anything left in /tmp by an earlier session). MARCA_UML_TMPDIR overrides.
#  - con=null con0=fd:0,fd:1 with stdin from /dev/null: prints a harmless
#    "epollctl add err fd 0" and keeps the console on our log file.
#  - No ulimit changes were needed as root; UML needs ~256M of address space
#    (MARCA_UML_MEM sets the guest RAM: the SITL tests run two processes).
#  - uml_dir= keeps its mconsole/umid files in WORK_DIR instead of ~/.uml.
#  - Exit codes: 77 = UML not installed (ctest SKIP), 1 = tests failed or UML
#    did not boot (the message says which, the console log is printed).
#  - linux.uml sometimes exits 134 ("Aborted") after a clean "System halted";
#    another reason to trust only WORK_DIR/result.
set -u

if [ "${1:-}" = "--inside" ]; then
  # ---------------------------------------------------------------- guest --
  BIN="$2"; WORK="$3"; shift 3
  export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
  export HOME="$WORK" MARCA_UML_WORK="$WORK"
  mount -t proc proc /proc
  mount -t sysfs sysfs /sys
  echo "booted $(date +%s.%N)" > "$WORK/booted"
  M="/usr/lib/uml/modules/$(uname -r)/kernel"
  setup_ok=1
  for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko \
           drivers/net/can/vcan.ko net/sched/sch_tbf.ko; do
    insmod "$M/$m" || { echo "uml: insmod $m failed"; setup_ok=0; }
  done
  # vcan0 classic (MTU 16), vcan1 CAN FD (MTU 72), vcan2 classic behind a slow
  # token-bucket qdisc so that flooding it fills the TX queue for real.
  ip link add dev vcan0 type vcan && ip link set vcan0 mtu 16 && ip link set up vcan0 || setup_ok=0
  ip link add dev vcan1 type vcan && ip link set vcan1 mtu 72 && ip link set up vcan1 || setup_ok=0
  ip link add dev vcan2 type vcan && ip link set vcan2 mtu 16 && ip link set up vcan2 || setup_ok=0
  tc qdisc add dev vcan2 root tbf rate 8kbit burst 200 limit 400 || setup_ok=0
  ip link set up lo
  if [ "$setup_ok" = 1 ]; then
    start=$(date +%s.%N)
    "$BIN" "$@" > "$WORK/gtest.log" 2>&1
    rc=$?
    end=$(date +%s.%N)
    echo "uml: tests took $(awk "BEGIN {printf \"%.2f\", $end - $start}") s (rc=$rc)"
  else
    echo "uml: CAN setup failed" > "$WORK/gtest.log"
    rc=3
  fi
  echo "rc=$rc" > "$WORK/result.tmp" && mv "$WORK/result.tmp" "$WORK/result"
  sync
  halt -f
fi

# ------------------------------------------------------------------- host --
BIN="${1:?usage: run_uml_tests.sh GTEST_BINARY WORK_DIR [TIMEOUT_S] [gtest args...]}"
WORK="${2:?usage: run_uml_tests.sh GTEST_BINARY WORK_DIR [TIMEOUT_S] [gtest args...]}"
TIMEOUT_S="${3:-120}"
[ $# -ge 3 ] && shift 3 || shift $#

UML=$(command -v linux.uml || true)
if [ -z "$UML" ]; then
  echo "SKIP: linux.uml not found (apt-get install user-mode-linux)" >&2
  exit 77
fi
[ -x "$BIN" ] || { echo "FAIL: test binary $BIN missing" >&2; exit 1; }

SELF=$(readlink -f "$0")
BIN=$(readlink -f "$BIN")
mkdir -p "$WORK"
WORK=$(readlink -f "$WORK")
mkdir -p "$WORK/uml"
rm -f "$WORK/result" "$WORK/result.tmp" "$WORK/booted" "$WORK/gtest.log" "$WORK/console.log" \
  "$WORK"/*.log
# /dev/shm must be writable, have room for guest RAM, and allow PROT_EXEC
# mappings (Docker mounts it noexec by default; UML then refuses to start).
shm_ok=0
if [ -w /dev/shm ] && ! awk '$2 == "/dev/shm" && $4 ~ /(^|,)noexec(,|$)/ {found=1} END {exit !found}' /proc/mounts \
   && [ "$(df -Pm /dev/shm 2>/dev/null | awk 'NR==2 {print $4}')" -gt 300 ] 2>/dev/null; then
  shm_ok=1
fi
if [ -n "${MARCA_UML_TMPDIR:-}" ]; then
  mkdir -p "$MARCA_UML_TMPDIR" && export TMPDIR="$MARCA_UML_TMPDIR"
elif [ "$shm_ok" = 1 ]; then
  export TMPDIR=/dev/shm
else
  mkdir -p "$WORK/tmp" && export TMPDIR="$WORK/tmp"
fi

# init= takes no arguments, so a two-line init script carries them.
INIT="$WORK/init.sh"
{
  echo "#!/bin/sh"
  # The guest's init starts with an empty environment: MARCA_SITL_* settings
  # (e.g. MARCA_SITL_KILLS) are carried over here.
  env | grep '^MARCA_SITL_[A-Z_]*=[0-9A-Za-z._/-]*$' | sed 's/^/export /'
  printf 'exec /bin/sh %s --inside %s %s' "'$SELF'" "'$BIN'" "'$WORK'"
  for a in "$@"; do printf " '%s'" "$a"; done
  echo
} > "$INIT"
chmod +x "$INIT"

t0=$(date +%s.%N)
timeout --kill-after=10 "$TIMEOUT_S" "$UML" root=/dev/root rootfstype=hostfs rootflags=/ rw \
  mem="${MARCA_UML_MEM:-256M}" uml_dir="$WORK/uml" init="$INIT" con=null con0=fd:0,fd:1 < /dev/null > "$WORK/console.log" 2>&1
uml_rc=$?
t1=$(date +%s.%N)
echo "uml: wall time $(awk "BEGIN {printf \"%.2f\", $t1 - $t0}") s (linux.uml exit $uml_rc)"
grep '^uml:' "$WORK/console.log" || true
if [ -f "$WORK/booted" ]; then
  tb=$(awk '{print $2}' "$WORK/booted")
  echo "uml: boot to init took $(awk "BEGIN {printf \"%.2f\", $tb - $t0}") s"
fi

[ -f "$WORK/gtest.log" ] && cat "$WORK/gtest.log"
if [ ! -f "$WORK/booted" ]; then
  echo "FAIL: user-mode Linux did not boot (linux.uml exit $uml_rc; 124 = timeout); console:" >&2
  tail -40 "$WORK/console.log" >&2
  exit 1
fi
if [ ! -f "$WORK/result" ]; then
  echo "FAIL: no result from inside UML (timeout after ${TIMEOUT_S}s or guest crash); console:" >&2
  tail -40 "$WORK/console.log" >&2
  exit 1
fi
rc=$(sed -n 's/^rc=//p' "$WORK/result")
if [ "$rc" != "0" ]; then
  echo "FAIL: tests inside UML failed (rc=$rc)" >&2
  exit 1
fi
echo "PASS: $(basename "$BIN") inside UML (rc=0)"
exit 0
