mesh: {path: a.ply}
plan:
  approaches:
    - {origin: [0, 0, 1], look_at: [0, 0, 0], up: [0, 1, 0], size: [0.1, 0.1], step: [3 mm, 1 mm]}
  standoff: 5 mm
simulate: {}
fuse:
