# The paper's abort experiment: the person cancels the navigation while the
# second elementary action (up corridor-2) is running.
name: abort
description: "Go to Ana's office, then 'stop' in corridor-2 during the second elementary action (Figure 8): the chair must stop and forget the mission."
map: ../worlds/lab/lab.yaml
places: ../worlds/lab/places.yaml
start: [8.0, 8.0, 0.0]
goal: "Ana's office"
seed: 7
duration_s: 75
battery_soc_pct: 85
commands:
  - at_s: 1.0
    say: "go to Ana's office"
  - at_s: 50.0
    say: "stop"
