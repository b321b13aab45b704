# The simulator (tools/sim, cairn-sim) with a static Ouster OS0-128 (1024x10, RNG19_RFL8_SIG16_NIR16,
# its IMU as a separate never-dropping source as in ouster-os0-128.yaml) instead of the spinning VLP-16, plus the Xsens MTi on a pseudo-terminal, CANopen track encoders on
# vcan0 and the TI mmWave radar. The simulator casts its beams with the same metadata file the decoder
# reads (config/ouster/, written by `cairn-sim --print-ouster-metadata 1024x10`). Keys and units:
# config/README.md; scenarios: tools/sim/scenarios/ (e.g. ouster-room.yaml).
description: "Simulator: static Ouster OS0-128 1024x10 over UDP, Xsens MTi on a pty, CANopen tracks, mmWave radar"
base_frame: base_link

sources:
  - name: os0
    device: ouster
    udp:
      receive_buffer_bytes: 16777216   # 24832-byte packets at 640/s, ~16 MB/s
      streams:
        - {name: data, port: 7502}
    expected_rate_hz: 640          # 1024 columns x 10 Hz / 16 columns per packet
    queue: {depth: 2048}
    mount:
      translation_m: [0.10, 0.0, 0.60]
      rotation_rpy_deg: [0.0, 0.0, 0.0]
    lidar:
      min_range_m: 0.3
      max_range_m: 50.0            # OS0 (wide view, short range)
    ouster:
      metadata_path: ../ouster/sim-os0-128-1024x10.json

  - name: os0_imu                  # the OS0's own IMU (LEGACY packets, 100 Hz), never dropped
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
