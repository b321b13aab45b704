# Test profile: one VLP-16 on the standard ports, recorded with small, frequent chunks.
description: "integration tests: a single VLP-16 over UDP"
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
    lidar: {min_range_m: 0.3, max_range_m: 100.0}
recording:
  compression: zstd
  chunk_max_duration_s: 0.25
health:
  period_s: 0.1
  stage_stall_s: 0.3
realtime:
  enabled: false
