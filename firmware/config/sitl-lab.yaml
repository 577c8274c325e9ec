# marca-fw on the virtual chair of the lab world (SITL): `marca chair --iface
# vcan0` runs sim/scenarios/default.yaml's chair on the bus, and
#   marca-fw --iface vcan0 --classic --config firmware/config/sitl-lab.yaml
# drives it with the MARCA agents. Keys not given keep firmware/config/default.yaml's
# values; docs/deploy.md documents every key. Relative paths are relative to this file.

mode: marca

world:
  map: ../../sim/worlds/lab/lab.yaml
  places: ../../sim/worlds/lab/places.yaml
  start: lab                  # the scenario's start, (8.00, 8.00, 0.00)

planner:
  priority: 0                 # SCHED_FIFO priority; 0 = normal (it never holds the loop up)
  cpu: -1
  period_ms: 10

learning:
  mode: rule                  # rule | frozen | online (tables in state_dir)
  state_dir: /var/lib/marca
  save_every_min: 10

chair:                        # the simulated chair's outline about the axle
  footprint_front_m: 0.60
  footprint_rear_m: 0.50
  width_m: 0.70

controller:
  wheel_radius_m: 0.17        # the simulated chair's wheels (sim/include/marca/sim/world.hpp)
  track_m: 0.56
  # The SITL tests run inside user-mode Linux, whose kernel runs every process
  # under ptrace: a task that takes 50 us on the chair's kernel takes 300-700 us
  # at p99 there (the timing report shows the real figures against these
  # budgets). Never on the chair: there the budgets are the ones in controller.hpp.
  budget_scale: 10
  # A stalled guest overruns several cycles in a row; 30 cycles (300 ms) is
  # what the drives allow our heartbeat anyway. On the chair: 3.
  failed_tolerance_cycles: 30

laser:
  profile: classic            # vcan0 in the SITL tests is a classic CAN bus

# User-mode Linux (the SITL tests' kernel) sometimes runs the chair's process
# 100+ ms late; on the chair these are 100 ms. Both stay below the 300 ms the
# drives allow our heartbeat, which is what stops the chair when marca-fw dies.
drives:
  tpdo_timeout_ms: 250        # TPDO1 age that makes a drive untrusted
joystick:
  timeout_ms: 250             # no frame for this long: joystick not alive

# The devices' liveness inside user-mode Linux: its one-CPU guest has been seen
# to run `marca chair` 309 ms late right after a marca-fw restart (the laser's
# heartbeat "lost" at a 300 ms limit, the chair latched stopped, a SitlUml
# kill-9 trial never moved again). The laser, BMS and joystick get 600 ms
# here; the drives keep 300 ms (their heartbeats are what the kill and freeze
# figures are about). On the chair: 300 ms, firmware/config/default.yaml.
nodes:
  laser:    {heartbeat_timeout_ms: 600}
  bms:      {heartbeat_timeout_ms: 600}
  joystick: {heartbeat_timeout_ms: 600}
safety:
  laser_stale_ms: 600
  joystick_stale_ms: 600
