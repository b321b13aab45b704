# Workshop with a presumed radiation source (thesis 7.2.1): a 23 m x 10 m hall with tables and
# shelves, a small narrow room at the rear behind a 1 m door (modelled open), the robot starting in the
# top-left corner and the source on the rear table at the right end (x 21.0, y 8.6, z 0.9), seen by
# the robot's bGeigie dosimeter: 50 µSv/h at 1 m (about a 1.2 GBq Cs-137 source), 0.1 µSv/h background.
description: "23 m x 10 m workshop with tables, a door and a small rear room"
profile: ../../../config/profiles/sim.yaml
duration_s: 180
materials:
  - {name: concrete, reflectivity: 0.25}
  - {name: wood, reflectivity: 0.55}
  - {name: drywall, reflectivity: 0.7}
  - {name: metal, reflectivity: 0.15}
  - {name: gravel, reflectivity: 0.2}
  - {name: foliage, reflectivity: 0.35}

world:
  boxes:
    - {center_m: [11.5, 5, -0.05], size_m: [23.2, 10.2, 0.1], material: concrete}
    - {center_m: [11.5, -0.05, 2], size_m: [23.2, 0.1, 4], material: concrete}
    - {center_m: [-0.05, 5, 2], size_m: [0.1, 10, 4], material: concrete}
    - {center_m: [23.05, 5, 2], size_m: [0.1, 10, 4], material: concrete}
    - {center_m: [7.95, 10.05, 2], size_m: [16.2, 0.1, 4], rotation_rpy_deg: [0, 0, 0], material: concrete}
    - {center_m: [20.05, 10.05, 2], size_m: [6.2, 0.1, 4], rotation_rpy_deg: [0, 0, 0], material: concrete}
    - {center_m: [17, 11.25, -0.05], size_m: [6.2, 2.7, 0.1], material: concrete}
    - {center_m: [14, 11.25, 1.25], size_m: [2.6, 0.1, 2.5], rotation_rpy_deg: [0, 0, 90], material: drywall}
    - {center_m: [20, 11.25, 1.25], size_m: [2.6, 0.1, 2.5], rotation_rpy_deg: [0, 0, 90], material: drywall}
    - {center_m: [17, 12.5, 1.25], size_m: [6.1, 0.1, 2.5], rotation_rpy_deg: [0, 0, 0], material: drywall}
    - {center_m: [5, 3, 0.85], size_m: [2, 1, 0.05], material: wood}
    - {center_m: [4.05, 2.55, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [4.05, 3.45, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [5.95, 2.55, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [5.95, 3.45, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [10, 6.5, 0.85], size_m: [2.4, 1, 0.05], material: wood}
    - {center_m: [8.85, 6.05, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [8.85, 6.95, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [11.15, 6.05, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [11.15, 6.95, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [15, 3, 0.85], size_m: [2, 1, 0.05], material: wood}
    - {center_m: [14.05, 2.55, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [14.05, 3.45, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [15.95, 2.55, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [15.95, 3.45, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [21, 8.6, 0.85], size_m: [2, 0.9, 0.05], material: wood}
    - {center_m: [20.05, 8.2, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [20.05, 9, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [21.95, 8.2, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [21.95, 9, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [19, 4, 0.85], size_m: [1.6, 0.8, 0.05], material: wood}
    - {center_m: [18.25, 3.65, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [18.25, 4.35, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [19.75, 3.65, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [19.75, 4.35, 0.42], size_m: [0.05, 0.05, 0.84], material: metal}
    - {center_m: [8, 9.6, 1], size_m: [4, 0.6, 2], material: metal}
    - {center_m: [1, 5, 0.6], size_m: [0.8, 1.2, 1.2], material: metal}
    - {center_m: [12.5, 1, 0.75], size_m: [1.5, 1, 1.5], material: wood}
  cylinders:
    - {center_m: [3.0, 7.5, 0.45], radius_m: 0.3, length_m: 0.9, material: metal}   # drums
    - {center_m: [3.7, 7.5, 0.45], radius_m: 0.3, length_m: 0.9, material: metal}
    - {center_m: [17.0, 7.0, 1.5], radius_m: 0.2, length_m: 3.0, material: concrete}  # pillar

robot:
  track_width_m: 0.55
  track_length_m: 0.9
  start_m: [1.0, 9.0]
  start_yaw_deg: 0
  path:
    - {to_m: [7.5, 8.5], speed_m_s: 0.4}
    - {to_m: [13.0, 8.3], speed_m_s: 0.4}
    - {to_m: [19.5, 7.2], speed_m_s: 0.4}
    - {to_m: [21.0, 7.6], speed_m_s: 0.2}
    - {wait_s: 5.0}
    - {to_m: [22.0, 5.5], speed_m_s: 0.3}
    - {to_m: [21.5, 1.5], speed_m_s: 0.4}
    - {to_m: [12.0, 2.0], speed_m_s: 0.4}
    - {to_m: [8.0, 4.8], speed_m_s: 0.4}
    - {to_m: [2.5, 4.8], speed_m_s: 0.4}
    - {to_m: [16.5, 8.5], speed_m_s: 0.4}
    - {to_m: [16.5, 11.3], speed_m_s: 0.2}
    - {to_m: [14.8, 11.3], speed_m_s: 0.2}
    - {to_m: [16.5, 11.3], speed_m_s: 0.2}
    - {to_m: [16.5, 8.5], speed_m_s: 0.2}
    - {to_m: [1.0, 9.0], speed_m_s: 0.4}

sensors:
  vlp16: {rpm: 600, range_noise_m: 0.01}
  imu: {rate_hz: 400}
  tracks: {}
  radar: {}
  dosimeter:
    sources:
      - {position_m: [21.0, 8.6, 0.9], dose_rate_usv_h_at_1m: 50}
    background_usv_h: 0.1
    attenuation_per_m: 15
