# Test profile: one VLP-32C on the standard Velodyne ports (rosbag2 import and replay tests).
description: "integration tests: a single VLP-32C over UDP"
base_frame: base_link
sources:
  - name: vlp32c
    device: velodyne_vlp32c
    udp:
      streams:
        - {name: data, port: 2368}
        - {name: position, port: 8308}
    expected_rate_hz: 754
    queue: {depth: 4096}
    lidar: {min_range_m: 0.4, max_range_m: 100.0}
realtime:
  enabled: false
