# Offline replay of the classic 2D laser benchmark logs (Radish / Freiburg "corrected" CARMEN logs:
# FLASER ranges + ODOM). Replay only: no device is opened. Keys and units: config/README.md.
description: "2D laser benchmark logs (CARMEN FLASER + ODOM), replay only"
base_frame: base_link

sources:
  - name: front_laser
    device: carmen_laser_log
    replay_only: true
    critical: false                # read from a file: no liveness monitoring
    queue: {depth: 1024, overflow: never_drop}   # replay must not lose scans
    lidar:
      min_range_m: 0.1
      max_range_m: 80.0            # the SICK LMS writes 81.91 m for "no return"

realtime:
  enabled: false

mapping:
  voxel_size_m: 0.05
