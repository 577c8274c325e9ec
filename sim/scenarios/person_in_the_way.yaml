# A person stands in the middle of corridor-1, 0.6 m free on either side:
# nothing fits past them. The chair stops, says "excuse me" through the HMI,
# the person steps aside, and the chair goes on.
name: person_in_the_way
description: "A person standing in the middle of corridor-1: 'excuse me', they step aside."
map: ../worlds/lab/lab.yaml
places: ../worlds/lab/places.yaml
start: [8.0, 8.0, 0.0]
goal: "Ana's office"
seed: 6
duration_s: 240
battery_soc_pct: 85
commands:
  - at_s: 1.0
    say: "go to Ana's office"
people:
  - name: in-the-way
    start_s: 239.0
    speed_mps: 1.0
    radius_m: 0.3
    path: [[18.0, 11.0], [17.99, 11.0]]  # facing the chair (west): "aside" is across the corridor
