# The simulator (tools/sim): a VLP-16 sending UDP to this host, an Xsens MTi on a pseudo-terminal and
# CANopen track encoders on the virtual CAN bus vcan0. Keys and units: config/README.md.
description: "Simulator: VLP-16 over UDP, Xsens MTi on a pty, CANopen tracks on vcan0"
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
    mount:
      translation_m: [0.10, 0.0, 0.60]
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

realtime:
  enabled: false                   # the simulator runs without CAP_SYS_NICE
