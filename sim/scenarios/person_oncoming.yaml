# A person walks along the ward's 2.2 m corridor against the chair, past the
# cart: they meet where 1.5 m is free beside the cart or in the open corridor,
# and pass each other.
name: person_oncoming
description: "A person walking against the chair in the ward's corridor."
map: ../worlds/ward/ward.yaml
places: ../worlds/ward/places.yaml
start: [2.14, 3.95, -1.5708]
goal: "room 12"
seed: 8
duration_s: 160
battery_soc_pct: 85
commands:
  - at_s: 1.0
    say: "go to room 12"
people:
  - name: oncoming
    start_s: 6.0
    speed_mps: 0.9
    radius_m: 0.28
    path: [[27.5, 7.6], [1.0, 7.6]]
