intrinsics: {width: 64, height: 48, fx: 50, fy: 50, cx: 32, cy: 24}
frames:
  - depth: depth_00.png
    T_world_camera: {xyz: [0, 0, 1], quat_wxyz: [1, 0, 0, 0]}
