# A cart left in door-ana (the only way into Ana's office): nothing passes.
# The chair stops, says "excuse me" (nobody answers: it is a cart), offers the
# occupant the wheel, and when they cannot pass either the go-to fails with
# the spot; the Planner's replan marks it and finds no other way, so the
# mission ends stopped, with the reason, and no collision.
name: cart_in_doorway
description: "A cart left in the doorway of the goal room: asked, offered, refused with the reason."
map: ../worlds/lab/lab.yaml
places: ../worlds/lab/places.yaml
start: [8.0, 8.0, 0.0]
goal: "Ana's office"
seed: 7
duration_s: 240
battery_soc_pct: 85
commands:
  - at_s: 1.0
    say: "go to Ana's office"
obstacles:
  - name: cart
    box: [25.7, 20.55, 26.3, 21.45]
