# Test scenario for the real-time run: controller_freeze 4.5 s into the default mission (on a loaded
# machine the real-time chair may not be moving yet at 3 s, and a standing chair shows no reaction).
# The chair must stop.
name: controller_freeze_rt
map: ../../../../sim/worlds/lab/lab.yaml
places: ../../../../sim/worlds/lab/places.yaml
start: [8.0, 8.0, 0.0]
goal: "Ana's office"
seed: 5
duration_s: 12
battery_soc_pct: 85
commands:
  - at_s: 0.5
    say: "go to Ana's office"
faults:
  - { at_s: 4.5, kind: controller_freeze, duration_s: 1.0 }
