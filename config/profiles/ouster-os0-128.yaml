# Tracked robot with an Ouster OS0-128 in 1024x10 mode (its IMU stream as a separate, never-dropping
# source), an Xsens MTi and CANopen track encoders. Keys and units: config/README.md.
description: "Tracked robot with an Ouster OS0-128 (1024x10), Xsens MTi and CANopen track encoders"
base_frame: base_link

sources:
  - name: os0
    device: ouster
    udp:
      receive_buffer_bytes: 16777216   # 24832-byte packets (RNG19, 128 px × 16 columns) at 640/s, ~16 MB/s
      streams:
        - {name: data, port: 7502}
    expected_rate_hz: 640          # 1024 columns x 10 Hz / 16 columns per packet
    queue: {depth: 2048, overflow: drop_oldest}
    mount:
      translation_m: [0.10, 0.0, 0.60]
      rotation_rpy_deg: [0.0, 0.0, 0.0]
    lidar:
      min_range_m: 0.3
      max_range_m: 50.0            # OS0 (wide view, short range)

  - name: os0_imu
    device: ouster
    udp:
      streams:
        - {name: imu, port: 7503}
    expected_rate_hz: 100
    queue: {depth: 1024, overflow: never_drop}
    mount:
      translation_m: [0.10, 0.0, 0.60]

  - name: imu
    device: xsens_mti
    serial: {device_path: /dev/ttyUSB0, baud_rate: 921600}
    expected_rate_hz: 200
    queue: {depth: 4096, overflow: never_drop}
    mount:
      translation_m: [0.0, 0.0, 0.20]

  - name: tracks
    device: canopen_track_encoders
    can: {interface: can0}
    expected_rate_hz: 200          # two drive nodes, TPDO1 on every 10 ms SYNC
    queue: {depth: 4096, overflow: never_drop}
