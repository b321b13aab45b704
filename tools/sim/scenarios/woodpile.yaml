# Loose woodpile (thesis 7.1.2, sequence 2): a pile of round logs in three layers that the robot climbs
# over; the logs give way under the tracks (slip region with jitter), so the track odometry overestimates
# the motion while the lidar sees the true one.
description: "Loose woodpile of round logs that slips under the tracks, in a 10 m x 6 m hall"
profile: ../../../config/profiles/sim.yaml
duration_s: 80
materials:
  - {name: concrete, reflectivity: 0.25}
  - {name: wood, reflectivity: 0.55}
  - {name: drywall, reflectivity: 0.7}
  - {name: metal, reflectivity: 0.15}
  - {name: gravel, reflectivity: 0.2}
  - {name: foliage, reflectivity: 0.35}

world:
  boxes:
    - {center_m: [5, 3, -0.05], size_m: [10.2, 6.2, 0.1], material: concrete}
    - {center_m: [5, -0.05, 1.5], size_m: [10.2, 0.1, 3], material: drywall}
    - {center_m: [5, 6.05, 1.5], size_m: [10.2, 0.1, 3], material: drywall}
    - {center_m: [-0.05, 3, 1.5], size_m: [0.1, 6, 3], material: drywall}
    - {center_m: [10.05, 3, 1.5], size_m: [0.1, 6, 3], material: drywall}
    - {center_m: [8.5, 5.0, 0.5], size_m: [1.2, 0.8, 1.0], material: wood}
  cylinders:   # logs along y, three layers
    - {center_m: [3, 3, 0.06], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.12, 3, 0.06], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.24, 3, 0.06], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.36, 3, 0.06], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.48, 3, 0.06], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.6, 3, 0.06], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.72, 3, 0.06], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.84, 3, 0.06], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.96, 3, 0.06], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [4.08, 3, 0.06], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [4.2, 3, 0.06], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [4.32, 3, 0.06], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.06, 3, 0.164], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.18, 3, 0.164], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.3, 3, 0.164], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.42, 3, 0.164], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.54, 3, 0.164], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.66, 3, 0.164], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.78, 3, 0.164], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.9, 3, 0.164], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [4.02, 3, 0.164], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [4.14, 3, 0.164], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [4.26, 3, 0.164], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.12, 3, 0.268], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.24, 3, 0.268], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.36, 3, 0.268], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.48, 3, 0.268], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.6, 3, 0.268], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.72, 3, 0.268], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.84, 3, 0.268], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [3.96, 3, 0.268], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [4.08, 3, 0.268], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}
    - {center_m: [4.2, 3, 0.268], radius_m: 0.06, length_m: 1.6, rotation_rpy_deg: [90, 0, 0], segments: 16, material: wood}

robot:
  start_m: [1.0, 3.0]
  start_yaw_deg: 0
  path:
    - {to_m: [7.5, 3.0], speed_m_s: 0.25}
    - {wait_s: 1.0}
    - {to_m: [1.0, 3.0], speed_m_s: 0.25}
  loop_path: true
  slip_regions:
    - {min_m: [2.8, 2.0], max_m: [4.9, 4.0], slip: 0.3, jitter: 0.15}

sensors:
  vlp16: {rpm: 600, range_noise_m: 0.01}
  imu: {rate_hz: 400}
  tracks: {}
  radar: {}
