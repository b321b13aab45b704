# RoboCup Rescue "Mobility 4 - Elevated Ramps" (thesis 7.1.2, sequence 4): a diagonal hill terrain of
# 60 cm x 60 cm elements with 15 degree sloped tops, at heights rising and falling along the diagonal.
description: "Elevated diagonal ramps of 60 cm blocks with sloped tops"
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
    - {center_m: [2.4, 1.8, -0.05], size_m: [8, 5.8, 0.1], material: concrete}
    - {center_m: [2.4, -1.05, 1.25], size_m: [8, 0.1, 2.5], material: wood}
    - {center_m: [2.4, 4.65, 1.25], size_m: [8, 0.1, 2.5], material: wood}
    - {center_m: [-1.55, 1.8, 1.25], size_m: [0.1, 5.6, 2.5], material: wood}
    - {center_m: [6.35, 1.8, 1.25], size_m: [0.1, 5.6, 2.5], material: wood}
  ramps:
    - {start_m: [0, 0.3], length_m: 0.6, width_m: 0.6, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [0, 0.9], length_m: 0.6, width_m: 0.6, base_z_m: 0.16, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [0, 1.5], length_m: 0.6, width_m: 0.6, base_z_m: 0.48, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [0, 2.1], length_m: 0.6, width_m: 0.6, base_z_m: 0.32, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [0, 2.7], length_m: 0.6, width_m: 0.6, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [0, 3.3], length_m: 0.6, width_m: 0.6, base_z_m: 0.16, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [0.6, 0.3], length_m: 0.6, width_m: 0.6, base_z_m: 0.16, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [0.6, 0.9], length_m: 0.6, width_m: 0.6, base_z_m: 0.48, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [0.6, 1.5], length_m: 0.6, width_m: 0.6, base_z_m: 0.32, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [0.6, 2.1], length_m: 0.6, width_m: 0.6, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [0.6, 2.7], length_m: 0.6, width_m: 0.6, base_z_m: 0.16, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [0.6, 3.3], length_m: 0.6, width_m: 0.6, base_z_m: 0.48, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [1.2, 0.3], length_m: 0.6, width_m: 0.6, base_z_m: 0.48, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [1.2, 0.9], length_m: 0.6, width_m: 0.6, base_z_m: 0.32, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [1.2, 1.5], length_m: 0.6, width_m: 0.6, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [1.2, 2.1], length_m: 0.6, width_m: 0.6, base_z_m: 0.16, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [1.2, 2.7], length_m: 0.6, width_m: 0.6, base_z_m: 0.48, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [1.2, 3.3], length_m: 0.6, width_m: 0.6, base_z_m: 0.32, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [1.8, 0.3], length_m: 0.6, width_m: 0.6, base_z_m: 0.32, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [1.8, 0.9], length_m: 0.6, width_m: 0.6, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [1.8, 1.5], length_m: 0.6, width_m: 0.6, base_z_m: 0.16, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [1.8, 2.1], length_m: 0.6, width_m: 0.6, base_z_m: 0.48, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [1.8, 2.7], length_m: 0.6, width_m: 0.6, base_z_m: 0.32, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [1.8, 3.3], length_m: 0.6, width_m: 0.6, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [2.4, 0.3], length_m: 0.6, width_m: 0.6, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [2.4, 0.9], length_m: 0.6, width_m: 0.6, base_z_m: 0.16, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [2.4, 1.5], length_m: 0.6, width_m: 0.6, base_z_m: 0.48, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [2.4, 2.1], length_m: 0.6, width_m: 0.6, base_z_m: 0.32, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [2.4, 2.7], length_m: 0.6, width_m: 0.6, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [2.4, 3.3], length_m: 0.6, width_m: 0.6, base_z_m: 0.16, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [3, 0.3], length_m: 0.6, width_m: 0.6, base_z_m: 0.16, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [3, 0.9], length_m: 0.6, width_m: 0.6, base_z_m: 0.48, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [3, 1.5], length_m: 0.6, width_m: 0.6, base_z_m: 0.32, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [3, 2.1], length_m: 0.6, width_m: 0.6, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [3, 2.7], length_m: 0.6, width_m: 0.6, base_z_m: 0.16, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [3, 3.3], length_m: 0.6, width_m: 0.6, base_z_m: 0.48, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [3.6, 0.3], length_m: 0.6, width_m: 0.6, base_z_m: 0.48, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [3.6, 0.9], length_m: 0.6, width_m: 0.6, base_z_m: 0.32, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [3.6, 1.5], length_m: 0.6, width_m: 0.6, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [3.6, 2.1], length_m: 0.6, width_m: 0.6, base_z_m: 0.16, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [3.6, 2.7], length_m: 0.6, width_m: 0.6, base_z_m: 0.48, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [3.6, 3.3], length_m: 0.6, width_m: 0.6, base_z_m: 0.32, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [4.2, 0.3], length_m: 0.6, width_m: 0.6, base_z_m: 0.32, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [4.2, 0.9], length_m: 0.6, width_m: 0.6, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [4.2, 1.5], length_m: 0.6, width_m: 0.6, base_z_m: 0.16, rise_m: 0.16, solid: true, material: wood}
    - {start_m: [4.2, 2.1], length_m: 0.6, width_m: 0.6, base_z_m: 0.48, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [4.2, 2.7], length_m: 0.6, width_m: 0.6, base_z_m: 0.32, rise_m: -0.16, solid: true, material: wood}
    - {start_m: [4.2, 3.3], length_m: 0.6, width_m: 0.6, base_z_m: 0, rise_m: 0.16, solid: true, material: wood}

robot:
  start_m: [-0.8, 1.8]
  start_yaw_deg: 0
  path:
    - {to_m: [5.5, 1.8], speed_m_s: 0.2}
    - {to_m: [5.5, 0.6], speed_m_s: 0.2}
    - {to_m: [-0.8, 3.0], speed_m_s: 0.2}
    - {to_m: [-0.8, 1.8], speed_m_s: 0.2}
  loop_path: true

sensors:
  vlp16: {rpm: 600, range_noise_m: 0.01}
  imu: {rate_hz: 400}
  tracks: {}
  radar: {}
