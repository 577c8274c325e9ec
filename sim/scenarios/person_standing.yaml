# A person stands in the lab's 2 m corridor-1 on the way to Ana's office,
# leaving 1.0 m beside them: the chair (0.70 m wide) passes on the local
# planner's path, slowly, without stopping or asking.
name: person_standing
description: "A person standing in corridor-1, 1.0 m free beside them: passed."
map: ../worlds/lab/lab.yaml
places: ../worlds/lab/places.yaml
start: [8.0, 8.0, 0.0]
goal: "Ana's office"
seed: 5
duration_s: 240
battery_soc_pct: 85
commands:
  - at_s: 1.0
    say: "go to Ana's office"
people:
  - name: standing
    start_s: 239.0
    speed_mps: 1.0
    radius_m: 0.25
    path: [[18.0, 11.35], [18.01, 11.35]]
