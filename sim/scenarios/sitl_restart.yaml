# SITL (tests/firmware/sitl): the person asks for Ana's office, the test kills
# marca-fw with SIGKILL while the chair drives and starts a new one. The person
# asks again at 45 s: the restarted controller must not move the chair before
# that, and moves it after.
name: sitl_restart
description: "Go to Ana's office; the controller is killed and restarted; the person asks again at 45 s."
map: ../worlds/lab/lab.yaml
places: ../worlds/lab/places.yaml
start: [8.0, 8.0, 0.0]
goal: "Ana's office"
seed: 11
duration_s: 90
battery_soc_pct: 85
commands:
  - at_s: 1.0
    say: "go to Ana's office"
  - at_s: 45.0
    say: "go to Ana's office"
