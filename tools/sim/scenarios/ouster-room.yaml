# A 10 m x 6 m hall with crates and a pillar, seen by a static Ouster OS0-128 (1024x10) on the robot
# (config/profiles/sim-ouster.yaml) while it drives a short loop. The Ouster counterpart of the VLP-16
# scenarios: its recordings replay with `cairnd --config config/profiles/sim-ouster.yaml`.
description: "10 m x 6 m hall with crates and a pillar, static Ouster OS0-128 1024x10"
profile: ../../../config/profiles/sim-ouster.yaml
duration_s: 30
materials:
  - {name: concrete, reflectivity: 0.25}
  - {name: wood, reflectivity: 0.55}
  - {name: drywall, reflectivity: 0.7}
  - {name: metal, reflectivity: 0.15}

world:
  boxes:
    - {center_m: [0, 0, -0.05], size_m: [10.4, 6.4, 0.1], material: concrete}
    - {center_m: [0, 0, 3.05], size_m: [10.4, 6.4, 0.1], material: concrete}
    - {center_m: [5.1, 0, 1.5], size_m: [0.2, 6.4, 3], material: drywall}
    - {center_m: [-5.1, 0, 1.5], size_m: [0.2, 6.4, 3], material: drywall}
    - {center_m: [0, 3.1, 1.5], size_m: [10.4, 0.2, 3], material: drywall}
    - {center_m: [0, -3.1, 1.5], size_m: [10.4, 0.2, 3], material: drywall}
    - {center_m: [2.5, 1.5, 0.4], size_m: [0.8, 0.8, 0.8], rotation_rpy_deg: [0, 0, 20], material: wood}
    - {center_m: [-2.0, -1.8, 0.6], size_m: [1.2, 0.6, 1.2], material: wood}
    - {center_m: [3.5, -2.0, 0.25], size_m: [0.5, 1.5, 0.5], material: metal}
  cylinders:
    - {center_m: [-1.0, 1.5, 1.5], radius_m: 0.25, length_m: 3.0, material: concrete}

robot:
  start_m: [-3.5, 0.0]
  start_yaw_deg: 0
  path:
    - {wait_s: 1.0}
    - {to_m: [3.0, 0.0], speed_m_s: 0.4}
    - {to_m: [3.0, -1.0], speed_m_s: 0.3}
    - {to_m: [-3.5, -1.0], speed_m_s: 0.4}

sensors:
  lidar: {type: ouster_os0_128, mode: 1024x10, range_noise_m: 0.01, imu_source: os0_imu}
  imu: {rate_hz: 400}
  tracks: {}
  radar: {}
