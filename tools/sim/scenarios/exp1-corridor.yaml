# RoboCup EXP1: a narrow 1.2 m wide wave-shaped corridor inside a 7.2 m x 2.4 m area whose floor is
# continuous 15 degree pitch ramps (0.6 m up, 0.6 m down) across the whole width.
description: "1.2 m wave corridor on continuous ramps (RoboCup EXP1, 7.2 m x 2.4 m)"
profile: ../../../config/profiles/sim.yaml
duration_s: 90
materials:
  - {name: concrete, reflectivity: 0.25}
  - {name: wood, reflectivity: 0.55}
  - {name: drywall, reflectivity: 0.7}
  - {name: metal, reflectivity: 0.15}
  - {name: gravel, reflectivity: 0.2}
  - {name: foliage, reflectivity: 0.35}

world:
  boxes:
    - {center_m: [3.6, 1.2, -0.05], size_m: [9.4, 2.6, 0.1], material: concrete}
    - {center_m: [3.6, -0.05, 1], size_m: [9.4, 0.1, 2], material: wood}
    - {center_m: [3.6, 2.45, 1], size_m: [9.4, 0.1, 2], material: wood}
    - {center_m: [-1.05, 1.2, 1], size_m: [0.1, 2.4, 2], material: wood}
    - {center_m: [8.25, 1.2, 1], size_m: [0.1, 2.4, 2], material: wood}
    - {center_m: [0.3, 1.952, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, 26.802], material: wood}
    - {center_m: [0.3, 0.752, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, 26.802], material: wood}
    - {center_m: [0.9, 2.103, 0.6], size_m: [0.65, 0.05, 1.2], rotation_rpy_deg: [0, 0, 0], material: wood}
    - {center_m: [0.9, 0.903, 0.6], size_m: [0.65, 0.05, 1.2], rotation_rpy_deg: [0, 0, 0], material: wood}
    - {center_m: [1.5, 1.952, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, -26.802], material: wood}
    - {center_m: [1.5, 0.752, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, -26.802], material: wood}
    - {center_m: [2.1, 1.648, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, -26.802], material: wood}
    - {center_m: [2.1, 0.448, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, -26.802], material: wood}
    - {center_m: [2.7, 1.497, 0.6], size_m: [0.65, 0.05, 1.2], rotation_rpy_deg: [0, 0, 0], material: wood}
    - {center_m: [2.7, 0.297, 0.6], size_m: [0.65, 0.05, 1.2], rotation_rpy_deg: [0, 0, 0], material: wood}
    - {center_m: [3.3, 1.648, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, 26.802], material: wood}
    - {center_m: [3.3, 0.448, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, 26.802], material: wood}
    - {center_m: [3.9, 1.952, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, 26.802], material: wood}
    - {center_m: [3.9, 0.752, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, 26.802], material: wood}
    - {center_m: [4.5, 2.103, 0.6], size_m: [0.65, 0.05, 1.2], rotation_rpy_deg: [0, 0, 0], material: wood}
    - {center_m: [4.5, 0.903, 0.6], size_m: [0.65, 0.05, 1.2], rotation_rpy_deg: [0, 0, 0], material: wood}
    - {center_m: [5.1, 1.952, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, -26.802], material: wood}
    - {center_m: [5.1, 0.752, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, -26.802], material: wood}
    - {center_m: [5.7, 1.648, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, -26.802], material: wood}
    - {center_m: [5.7, 0.448, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, -26.802], material: wood}
    - {center_m: [6.3, 1.497, 0.6], size_m: [0.65, 0.05, 1.2], rotation_rpy_deg: [0, 0, -0], material: wood}
    - {center_m: [6.3, 0.297, 0.6], size_m: [0.65, 0.05, 1.2], rotation_rpy_deg: [0, 0, -0], material: wood}
    - {center_m: [6.9, 1.648, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, 26.802], material: wood}
    - {center_m: [6.9, 0.448, 0.6], size_m: [0.722, 0.05, 1.2], rotation_rpy_deg: [0, 0, 26.802], material: wood}
  ramps:
    - {start_m: [0, 1.2], length_m: 0.6, width_m: 2.4, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [0.6, 1.2], length_m: 0.6, width_m: 2.4, base_z_m: 0.16, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [1.2, 1.2], length_m: 0.6, width_m: 2.4, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [1.8, 1.2], length_m: 0.6, width_m: 2.4, base_z_m: 0.16, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [2.4, 1.2], length_m: 0.6, width_m: 2.4, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [3, 1.2], length_m: 0.6, width_m: 2.4, base_z_m: 0.16, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [3.6, 1.2], length_m: 0.6, width_m: 2.4, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [4.2, 1.2], length_m: 0.6, width_m: 2.4, base_z_m: 0.16, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [4.8, 1.2], length_m: 0.6, width_m: 2.4, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [5.4, 1.2], length_m: 0.6, width_m: 2.4, base_z_m: 0.16, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [6, 1.2], length_m: 0.6, width_m: 2.4, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [6.6, 1.2], length_m: 0.6, width_m: 2.4, base_z_m: 0.16, rise_m: -0.16, solid: true, material: wood}

robot:
  track_width_m: 0.45
  start_m: [-0.6, 1.2]
  start_yaw_deg: 0
  path:
    - {to_m: [0.6, 1.503], speed_m_s: 0.2}
    - {to_m: [1.2, 1.503], speed_m_s: 0.2}
    - {to_m: [1.8, 1.2], speed_m_s: 0.2}
    - {to_m: [2.4, 0.897], speed_m_s: 0.2}
    - {to_m: [3, 0.897], speed_m_s: 0.2}
    - {to_m: [3.6, 1.2], speed_m_s: 0.2}
    - {to_m: [4.2, 1.503], speed_m_s: 0.2}
    - {to_m: [4.8, 1.503], speed_m_s: 0.2}
    - {to_m: [5.4, 1.2], speed_m_s: 0.2}
    - {to_m: [6, 0.897], speed_m_s: 0.2}
    - {to_m: [6.6, 0.897], speed_m_s: 0.2}
    - {to_m: [7.2, 1.2], speed_m_s: 0.2}
    - {to_m: [7.8, 1.2], speed_m_s: 0.2}
    - {wait_s: 1.0}
    - {to_m: [6.6, 0.897], speed_m_s: 0.2}
    - {to_m: [6, 0.897], speed_m_s: 0.2}
    - {to_m: [5.4, 1.2], speed_m_s: 0.2}
    - {to_m: [4.8, 1.503], speed_m_s: 0.2}
    - {to_m: [4.2, 1.503], speed_m_s: 0.2}
    - {to_m: [3.6, 1.2], speed_m_s: 0.2}
    - {to_m: [3, 0.897], speed_m_s: 0.2}
    - {to_m: [2.4, 0.897], speed_m_s: 0.2}
    - {to_m: [1.8, 1.2], speed_m_s: 0.2}
    - {to_m: [1.2, 1.503], speed_m_s: 0.2}
    - {to_m: [0.6, 1.503], speed_m_s: 0.2}
    - {to_m: [0, 1.2], speed_m_s: 0.2}
    - {to_m: [-0.6, 1.2], speed_m_s: 0.2}
  loop_path: true

sensors:
  vlp16: {rpm: 600, range_noise_m: 0.01}
  imu: {rate_hz: 400}
  tracks: {}
  radar: {}
