# Continuous pitch ramps (thesis 7.1.2, sequence 1): a hall with two rows of pitch ramps the robot drives
# over and back, so it pitches up and down quickly at every ramp crest; a pallet stack and walls give
# the lidar structure. Format: tools/sim/README.md.
description: "Double continuous pitch ramps in a 12 m x 8 m hall"
profile: ../../../config/profiles/sim.yaml
duration_s: 90

materials:
  - {name: concrete, reflectivity: 0.25}
  - {name: wood, reflectivity: 0.55}
  - {name: drywall, reflectivity: 0.7}

world:
  boxes:
    - {center_m: [6.0, 4.0, -0.05], size_m: [12.0, 8.0, 0.1], material: concrete}   # floor
    - {center_m: [6.0, -0.05, 1.5], size_m: [12.0, 0.1, 3.0], material: drywall}    # walls
    - {center_m: [6.0, 8.05, 1.5], size_m: [12.0, 0.1, 3.0], material: drywall}
    - {center_m: [-0.05, 4.0, 1.5], size_m: [0.1, 8.0, 3.0], material: drywall}
    - {center_m: [12.05, 4.0, 1.5], size_m: [0.1, 8.0, 3.0], material: drywall}
    - {center_m: [10.5, 6.5, 0.6], size_m: [1.2, 1.0, 1.2], material: wood}         # pallet stack
    - {center_m: [2.0, 6.8, 0.4], size_m: [0.8, 0.8, 0.8], material: wood}
  ramps:   # pairs of 15 degree ramps, crest to crest (up then down)
    - {start_m: [3.0, 3.0], length_m: 1.2, width_m: 2.0, rise_m: 0.32, solid: true, material: wood}
    - {start_m: [4.2, 3.0], length_m: 1.2, width_m: 2.0, base_z_m: 0.32, rise_m: -0.32, solid: true, material: wood}
    - {start_m: [5.4, 3.0], length_m: 1.2, width_m: 2.0, rise_m: 0.32, solid: true, material: wood}
    - {start_m: [6.6, 3.0], length_m: 1.2, width_m: 2.0, base_z_m: 0.32, rise_m: -0.32, solid: true, material: wood}

robot:
  start_m: [1.0, 3.0]
  start_yaw_deg: 0
  path:
    - {to_m: [9.5, 3.0], speed_m_s: 0.4}
    - {wait_s: 1.0}
    - {to_m: [9.5, 5.0], speed_m_s: 0.3}
    - {to_m: [1.0, 5.0], speed_m_s: 0.4}
    - {to_m: [1.0, 3.0], speed_m_s: 0.3}
  loop_path: true

sensors:
  vlp16: {rpm: 600, range_noise_m: 0.01}
  imu: {rate_hz: 400}
  tracks: {}
  radar: {}
