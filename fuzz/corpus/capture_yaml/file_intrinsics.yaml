intrinsics: intrinsics.yaml
depth_scale: 4000
frames:
  - {depth: depth_01.png, color: depth_02.png, T_world_camera: {xyz: [0.1, 0, 0.5], rpy: [180 deg, 0, 0]}}
  - {depth: depth_03.png}
