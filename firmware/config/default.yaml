# marca-fw default configuration: the MARCA bus layout (docs/canopen.md) and the
# controller settings. Every key is optional; a missing key keeps the value
# shown here. Unknown keys are errors (typos do not pass silently).
# Reference: docs/deploy.md "Configuration file".

bus:
  controller_id: 127          # our node id: heartbeat producer 0x77F, NMT master, SYNC producer
  sync_period_us: 10000       # SYNC every 10 ms; drive RPDOs apply and TPDOs answer on SYNC
  heartbeat_period_ms: 100    # our heartbeat; the drives stop on their own after controller_timeout_ms
  rx_budget_frames: 256       # frames read per control cycle at most (see docs/deploy.md)
  configure_timeout_ms: 10000 # whole bring-up: boot-ups + SDO configuration
  deactivate_timeout_ms: 1000 # shutdown: wait this long for the drives to confirm the quick stop
  poll_period_us: 1000        # bring-up/shutdown loop period
  bad_frame_limit: 5          # consecutive bad PDOs from a drive before it is no longer trusted

nodes:
  left_drive:  {id: 1, name: left drive,  boot_timeout_ms: 2000, heartbeat_timeout_ms: 300, inverted: false}
  right_drive: {id: 2, name: right drive, boot_timeout_ms: 2000, heartbeat_timeout_ms: 300, inverted: false}
  laser:       {id: 3, name: laser,    present: true, boot_timeout_ms: 2000, heartbeat_timeout_ms: 300}
  bms:         {id: 4, name: BMS,      present: true, boot_timeout_ms: 2000, heartbeat_timeout_ms: 300}
  joystick:    {id: 5, name: joystick, present: true, boot_timeout_ms: 2000, heartbeat_timeout_ms: 300}

drives:
  mode: profile_velocity          # or cyclic_sync_velocity (0x6060 = 3 or 9)
  quick_stop_option: 2            # 0x605A: quick-stop ramp, then Switch on disabled
  producer_heartbeat_ms: 100      # 0x1017 written to each drive
  controller_timeout_ms: 300      # 0x1016:01: the drive's limit for our heartbeat
  velocity_units_per_rad_s: 1000  # drive velocity unit = 0.001 rad/s at the wheel
  position_units_per_rad: 1000    # drive position unit = 0.001 rad at the wheel
  max_velocity_rad_s: 20          # commands beyond are refused (both wheels 0)
  plausible_velocity_rad_s: 40    # reported velocities beyond are bad frames
  step_timeout_ms: 500            # each CiA 402 state transition
  tpdo_timeout_ms: 100            # TPDO1 older than this = the drive is not trusted
  sdo_timeout_ms: 200

laser:
  profile: fd                 # fd (541 beams, 0.5 deg) or classic (136 beams, 2 deg)
  beams: 541
  rate_hz: 10
  timeout_ms: 300             # no scan for this long: laser not alive

bms:
  timeout_ms: 500             # no status frame for this long: BMS not alive

joystick:
  timeout_ms: 100             # no frame for this long: joystick not alive (neutral, deadman released)
  deadzone: 0.05

controller:
  period_us: 10000            # 100 Hz control loop
  wheel_radius_m: 0.165
  track_m: 0.56
  max_forward_mps: 1.2
  max_reverse_mps: 0.4
  max_yaw_rate_rad_s: 1.0
  max_accel_mps2: 0.6
  max_decel_mps2: 1.2
  max_yaw_accel_rad_s2: 2.0
  max_wheel_rad_s: 10         # must not exceed drives.max_velocity_rad_s
  failed_tolerance_cycles: 3  # supervision: failing cycles before EXPIRED (safe stop)
  budget_scale: 1             # multiplies every task's time budget (1 on the chair; see sitl-lab.yaml)

safety:
  laser_stale_ms: 300         # no scan for this long: latched quick stop
  joystick_stale_ms: 300      # no joystick data for this long: latched quick stop
  bms_critical_mask: 62       # alarm bits that stop the chair (all but bit 0, low SoC)
  require_laser: true
  require_joystick: true
  require_deadman: true       # the deadman switch must be held to move
