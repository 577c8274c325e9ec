# Test scenario for `marca chair` (chair_test.cpp): no goal; the person says
# "stop" 0.3 s after the mission start (both drives enabled) and the left drive
# faults at 0.5 s. Both count from the mission start, not the chair's start.
name: chair_stop
map: ../../../../sim/worlds/lab/lab.yaml
places: ../../../../sim/worlds/lab/places.yaml
start: [8.0, 8.0, 0.0]
seed: 5
duration_s: 12
battery_soc_pct: 85
commands:
  - at_s: 0.3
    say: "stop"
faults:
  - { at_s: 0.5, kind: drive_fault, target: left, emcy_code: 0x2310 }
