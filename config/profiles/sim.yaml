# The simulator (tools/sim, cairn-sim): a VLP-16 tilted 45 degrees on a spinning actuator sending UDP to
# this host, an Xsens MTi on a pseudo-terminal, CANopen track encoders on the virtual CAN bus vcan0 (not
# sent by `cairn-sim --live`: no vcan here; recordings carry them) and a TI mmWave radar on a second pty.
# The actuator angle is taken as constant speed; sim-index.yaml reads the simulated GPIO index pulse
# instead. Keys and units: config/README.md; scenarios: tools/sim/scenarios/.
description: "Simulator: tilted spinning VLP-16 over UDP, Xsens MTi on a pty, CANopen tracks, mmWave radar"
base_frame: base_link

sources:
  - name: vlp16
    device: velodyne_vlp16
    udp:
      streams:
        - {name: data, port: 2368}
        - {name: position, port: 8308}
    expected_rate_hz: 754
    queue: {depth: 4096}
    mount:                         # the sensor in base_link at actuator angle 0
      translation_m: [0.10, 0.0, 0.60]
      rotation_rpy_deg: [0.0, 45.0, 0.0]
    actuated_mount:
      tilt_deg: 45
      nominal_rate_hz: 0.5
      angle_source: constant_speed
      sweep_turns: 0.5
      actuator:
        translation_m: [0.10, 0.0, 0.50]
    lidar:
      min_range_m: 0.3
      max_range_m: 100.0

  - name: imu
    device: xsens_mti
    serial: {device_path: /tmp/cairn-sim/imu, baud_rate: 921600}
    expected_rate_hz: 100
    queue: {depth: 4096}
    mount:
      translation_m: [0.0, 0.0, 0.20]

  - name: tracks
    device: canopen_track_encoders
    can: {interface: vcan0}
    expected_rate_hz: 200
    queue: {depth: 4096}

  - name: radar
    device: ti_mmwave_radar
    serial: {device_path: /tmp/cairn-sim/radar, baud_rate: 921600}
    expected_rate_hz: 10
    critical: false
    queue: {depth: 64}
    mount:
      translation_m: [0.35, 0.0, 0.30]

  # Safecast bGeigie Nano: one log line every 5 s (only the workshop-radiation course simulates a
  # source); cairnd decodes the dose rate (summary.json `dosimeter`). Monitored at 0.2 lines/s: dead
  # after 25 s of silence (health.liveness_factor 5 / 0.2 Hz).
  - name: dosimeter
    device: safecast_bgeigie
    serial: {device_path: /tmp/cairn-sim/dosimeter, baud_rate: 9600}
    expected_rate_hz: 0.2
    critical: false
    queue: {depth: 64}
    mount:
      translation_m: [-0.20, 0.0, 0.45]

realtime:
  enabled: false                   # the simulator runs without CAP_SYS_NICE

# The submaps' 0.1 m level takes beams up to 20 m (the 0.3 m level takes all): on the 900 m loops
# course this cut peak RSS from 1.63 to 1.38 GB and ATE from 1.62 to 0.54 m (docs/BENCHMARKS.md).
# Indoor courses see few beams beyond it. The gravity term holds each control point's tilt to the
# wheel-inertial odometry's (accelerometer) up direction: on that course the odometry's height drift fell
# from 2.0 to 1.5 m RMSE and, with loop closure, the ATE from 0.37 to 0.08 m (weights 200-400 agree;
# 50-100 leave too much height drift for the z window).
odometry:
  submap_fine_max_range_m: 20
  gravity_weight: 200

# Loop closure (cairn map --loop-closure; off in cairnd so the demo replay stays odometry only). The
# search runs on the submaps' 0.3 m level (truncation 0.9 m): a correct revisit scores 0.15-0.45 with
# 60-100 % of the points on observed voxels, a partial one up to ~0.7, so the coarse threshold is loose
# and each accepted match is verified at its final pose (interpolated TSDF): refined matches mostly show
# an RMS of 0.05-0.18 m, matches whose refinement slid off (kept at the discrete pose) 0.19-0.45 m.
# The odometry drifts more in height than across outdoors, so the z window is wider than the default.
loop_closure:
  enabled: false
  search_level: 1
  max_mean_abs_tsdf_m: 0.8
  max_verified_rms_m: 0.2
  min_verified_fraction: 0.3
  search_window_z_m: 1.5
