# A drywall chamber with an S-shaped passage that fills with fog: density rises from 0 to 0.4 /m over
# 40 s from t = 10 s; lidar returns drop out or come back short from inside the fog, radar passes through.
description: "S-shaped drywall chamber filling with fog"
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
    - {center_m: [4.5, 3, -0.05], size_m: [9.2, 6.2, 0.1], material: concrete}
    - {center_m: [4.5, -0.05, 1.25], size_m: [9.2, 0.1, 2.5], material: drywall}
    - {center_m: [4.5, 6.05, 1.25], size_m: [9.2, 0.1, 2.5], material: drywall}
    - {center_m: [-0.05, 3, 1.25], size_m: [0.1, 6, 2.5], material: drywall}
    - {center_m: [9.05, 3, 1.25], size_m: [0.1, 6, 2.5], material: drywall}
    - {center_m: [3, 2, 1.25], size_m: [4.1, 0.1, 2.5], rotation_rpy_deg: [0, 0, 90], material: drywall}
    - {center_m: [6, 4, 1.25], size_m: [4.1, 0.1, 2.5], rotation_rpy_deg: [0, 0, -90], material: drywall}
  fog:
    - {min_m: [0.0, 0.0, 0.0], max_m: [9.0, 6.0, 2.5], density_per_m: 0.4, start_s: 10, fill_s: 40}

robot:
  start_m: [1.5, 1.0]
  start_yaw_deg: 90
  path:
    - {to_m: [1.5, 5.0], speed_m_s: 0.3}
    - {to_m: [4.5, 5.0], speed_m_s: 0.3}
    - {to_m: [4.5, 1.0], speed_m_s: 0.3}
    - {to_m: [7.5, 1.0], speed_m_s: 0.3}
    - {to_m: [7.5, 5.0], speed_m_s: 0.3}
    - {wait_s: 2.0}
    - {to_m: [7.5, 1.0], speed_m_s: 0.3}
    - {to_m: [4.5, 1.0], speed_m_s: 0.3}
    - {to_m: [4.5, 5.0], speed_m_s: 0.3}
    - {to_m: [1.5, 5.0], speed_m_s: 0.3}
    - {to_m: [1.5, 1.0], speed_m_s: 0.3}
  loop_path: true

sensors:
  vlp16: {rpm: 600, range_noise_m: 0.01}
  imu: {rate_hz: 400}
  tracks: {}
  radar: {}
