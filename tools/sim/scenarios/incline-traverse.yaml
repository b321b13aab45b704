# RoboCup Rescue "Maneuvering 3 - Traverse" (thesis 7.1.2, sequence 3): a 2.4 m long side incline of
# 30 degrees; the robot climbs straight up onto it, turns and drives along it rolled by 30 degrees, and
# returns the same way.
description: "2.4 m long 30 degree incline traverse lane"
profile: ../../../config/profiles/sim.yaml
duration_s: 70
materials:
  - {name: concrete, reflectivity: 0.25}
  - {name: wood, reflectivity: 0.55}
  - {name: drywall, reflectivity: 0.7}
  - {name: metal, reflectivity: 0.15}
  - {name: gravel, reflectivity: 0.2}
  - {name: foliage, reflectivity: 0.35}

world:
  boxes:
    - {center_m: [2.5, 0.5, -0.05], size_m: [7.2, 5.2, 0.1], material: concrete}
    - {center_m: [2.5, -2.05, 1.25], size_m: [7.2, 0.1, 2.5], material: wood}
    - {center_m: [2.5, 3.05, 1.25], size_m: [7.2, 0.1, 2.5], material: wood}
    - {center_m: [-1.05, 0.5, 1.25], size_m: [0.1, 5, 2.5], material: wood}
    - {center_m: [6.05, 0.5, 1.25], size_m: [0.1, 5, 2.5], material: wood}
  ramps:     # rises along +y: 30 degrees over 1.04 m, 2.4 m along x
    - {start_m: [2.0, 0.0], yaw_deg: 90, length_m: 1.04, width_m: 2.4, rise_m: 0.6, solid: true, material: wood}
    - {start_m: [2.0, 1.04], yaw_deg: 90, length_m: 0.6, width_m: 2.4, base_z_m: 0.6, rise_m: 0.0, solid: true, material: wood}

robot:
  start_m: [1.2, -1.2]
  start_yaw_deg: 90
  path:
    - {to_m: [1.2, 0.45], speed_m_s: 0.2}
    - {to_m: [2.8, 0.45], speed_m_s: 0.2}
    - {wait_s: 1.0}
    - {to_m: [1.2, 0.45], speed_m_s: 0.2}
    - {to_m: [1.2, -1.2], speed_m_s: 0.2}
  loop_path: true

sensors:
  vlp16: {rpm: 600, range_noise_m: 0.01}
  imu: {rate_hz: 400}
  tracks: {}
  radar: {}
