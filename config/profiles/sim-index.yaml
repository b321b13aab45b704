# The simulator profile config/profiles/sim.yaml with the actuator angle of the real robot
# (vlp16-tilted-spinning.yaml): from a GPIO index pulse, one edge per actuator turn at θ = 0, which
# cairn-sim writes into its recordings as GPIO edge records (tools/sim/README.md). Replay only in
# practice: cairn-sim --live does not emit the GPIO stream (cairnd has no loopback GPIO transport), so
# a live cairnd with this profile would open gpiochip0 line 17. Keys and units: config/README.md.
description: "Simulator with a GPIO index pulse: tilted spinning VLP-16 over UDP, Xsens MTi on a pty, CANopen tracks, mmWave radar"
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
      angle_source: gpio_index_pulse
      index_source: actuator_index
      sweep_turns: 0.5
      actuator:
        translation_m: [0.10, 0.0, 0.50]
    lidar:
      min_range_m: 0.3
      max_range_m: 100.0

  - name: actuator_index
    device: gpio_index_pulse
    gpio: {chip: gpiochip0, line: 17, edge: rising}
    expected_rate_hz: 0.5          # one pulse per actuator turn
    queue: {depth: 64}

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

realtime:
  enabled: false                   # the simulator runs without CAP_SYS_NICE
