# Tracked rescue robot: a VLP-16 tilted 45 degrees on a continuously spinning actuator (one index
# pulse per turn on a GPIO line), an Xsens MTi, CANopen track encoders, a TI mmWave radar and a
# V4L2 camera. Keys and units: config/README.md.
description: "Tracked robot with a VLP-16 tilted 45 deg on a spinning actuator, Xsens MTi, CANopen tracks, mmWave radar, camera"
base_frame: base_link

sources:
  - name: vlp16
    device: velodyne_vlp16
    udp:
      bind_address: 0.0.0.0
      receive_buffer_bytes: 8388608
      streams:
        - {name: data, port: 2368}
        - {name: position, port: 8308}
    expected_rate_hz: 754          # single-return data packets (position packets add 1 Hz)
    critical: true
    queue: {depth: 4096, overflow: drop_oldest}   # ~5 s of packets
    mount:                         # the sensor in base_link at actuator angle 0 (index pulse)
      translation_m: [0.10, 0.0, 0.55]
      rotation_rpy_deg: [0.0, 45.0, 0.0]
    actuated_mount:
      tilt_deg: 45
      nominal_rate_hz: 0.5
      angle_source: gpio_index_pulse
      index_source: actuator_index
      sweep_turns: 0.5
      actuator:                    # spin axis frame in base_link; z is the spin axis
        translation_m: [0.10, 0.0, 0.45]
        rotation_rpy_deg: [0.0, 0.0, 0.0]
    lidar:
      min_range_m: 0.4             # actuator and robot body
      max_range_m: 100.0
      sweep_cut: azimuth
      sweep_cut_azimuth_deg: 0.0

  - name: actuator_index
    device: gpio_index_pulse
    gpio: {chip: gpiochip0, line: 17, edge: rising}
    expected_rate_hz: 0.5          # one pulse per actuator turn
    critical: true
    queue: {depth: 64, overflow: never_drop}

  - name: imu
    device: xsens_mti
    serial: {device_path: /dev/ttyUSB0, baud_rate: 921600, read_chunk_bytes: 4096}
    expected_rate_hz: 400          # MTData2 at 400 Hz: ~45 % of 921600 bit/s
    critical: true
    queue: {depth: 8192, overflow: never_drop}
    xsens: {imu_rate_hz: 400, ack_timeout_s: 0.5, attempts: 3}   # configured at start-up (live only)
    mount:
      translation_m: [0.0, 0.0, 0.20]
      rotation_rpy_deg: [0.0, 0.0, 0.0]

  - name: tracks
    device: canopen_track_encoders
    can: {interface: can0, fd_frames: false}
    expected_rate_hz: 200          # two drive nodes, TPDO1 on every 10 ms SYNC
    critical: true
    queue: {depth: 4096, overflow: never_drop}

  - name: radar
    device: ti_mmwave_radar
    serial: {device_path: /dev/ttyACM1, baud_rate: 921600}
    expected_rate_hz: 10           # frameCfg period 100 ms
    critical: false
    queue: {depth: 64, overflow: drop_oldest}
    mount:
      translation_m: [0.35, 0.0, 0.30]
      rotation_rpy_deg: [0.0, 0.0, 0.0]

  - name: camera
    device: v4l2_camera
    v4l2: {device_path: /dev/video0, width: 640, height: 480, frame_rate_hz: 15, pixel_format: YUYV}
    expected_rate_hz: 15
    critical: false
    queue: {depth: 16, overflow: drop_oldest}
    mount:
      translation_m: [0.30, 0.0, 0.40]
      rotation_rpy_deg: [-90.0, 0.0, -90.0]   # optical frame: z forward, x right

recording:
  compression: zstd
  chunk_size_bytes: 4194304
  chunk_max_duration_s: 0.5
  queue_depth: 8192

health:
  period_s: 0.5
  liveness_factor: 5.0
  min_silence_s: 0.5
  stage_stall_s: 1.0

realtime:
  enabled: true
  source_priority: 50
  stage_priority: 40

mapping:
  voxel_size_m: 0.05
  max_points: 20000000
