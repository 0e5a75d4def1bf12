intrinsics: {width: 64, height: 48, fx: 50, fy: 50, cx: 32, cy: 24}
frames: &f [{depth: depth_00.png, T_world_camera: *f}]
