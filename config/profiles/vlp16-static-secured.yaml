# vlp16-static with the DDS outlet secured by DDS Security (docs/DDS.md "Secured mode"): only participants
# holding keys from tools/dds-keys can join, and only operators may write /cairn/command. Start cairnd with
# CAIRN_DDS_KEYS=<tools/dds-keys output> (and CAIRN_DDS_INTERFACE=<robot NIC> unless it is eth0).
# Otherwise the same robot as vlp16-static.yaml: a fixed VLP-16, an Xsens MTi and CANopen track encoders.
# Keys and units: config/README.md.
description: "Tracked robot with a fixed VLP-16, Xsens MTi and CANopen track encoders, DDS secured"
base_frame: base_link

sources:
  - name: vlp16
    device: velodyne_vlp16
    udp:                           # bind_address defaults to 0.0.0.0
      streams:
        - {name: data, port: 2368}
        - {name: position, port: 8308}
    expected_rate_hz: 754          # single-return data packets
    queue: {depth: 4096}           # lidar: drop_oldest by default
    mount:
      translation_m: [0.10, 0.0, 0.60]
      rotation_rpy_deg: [0.0, 0.0, 0.0]
    lidar:
      min_range_m: 0.3
      max_range_m: 100.0

  - name: imu
    device: xsens_mti
    serial: {device_path: /dev/ttyUSB0, baud_rate: 921600}
    expected_rate_hz: 200
    queue: {depth: 4096}           # IMU: never_drop by default
    xsens: {imu_rate_hz: 200}      # configure the MTData2 output at start-up (live only)
    mount:
      translation_m: [0.0, 0.0, 0.20]

  - name: tracks
    device: canopen_track_encoders
    can: {interface: can0}
    expected_rate_hz: 200          # two drive nodes, TPDO1 on every 10 ms SYNC
    queue: {depth: 4096}

dds:
  enabled: true
  domain_id: 0                                      # must equal tools/dds-keys --domain
  config_file: ../dds/cyclonedds-robot-secure.xml
