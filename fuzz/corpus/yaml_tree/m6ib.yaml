name: m6ib_in_yaml
opw: {a1: 150 mm, a2: -100 mm, b: 0, c1: 0.45, c2: 0.6, c3: 0.615, c4: 0.1}
offsets: [0, 0, -90 deg, 0, 0, 180 deg]
sign_corrections: [1, 1, -1, -1, -1, -1]
joint_limits:
  lower: [-2.9670, -1.5707, -2.9670, -3.3161, -2.4434, -6.2831]
  upper: [2.9670, 2.7925, 2.9670, 3.3161, 2.4434, 6.2831]
  velocity: [150 deg/s, 160 deg/s, 170 deg/s, 400 deg/s, 400 deg/s, 520 deg/s]
  acceleration: [500 deg/s^2, 500 deg/s^2, 500 deg/s^2, 1000 deg/s^2, 1000 deg/s^2, 1500 deg/s^2]
controller: {j23_factor: 1, base_to_world_xyz: [0, 0, 450 mm]}
