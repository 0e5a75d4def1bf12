# Plan a 5-axis ultrasonic scan over a doubly curved car-hood-like panel.
# Run: nde5d plan --job examples/panel/job.yaml --out out/panel
mesh:
  path: panel.ply          # relative to this file
  units: m
plan:
  approaches:
    - origin: [-0.668, 0.0, 1.0]   # m, centre of the approach rectangle, above the panel
      look_at: [-0.668, 0.0, 0.0]  # rays travel straight down
      up: [0, 1, 0]                # rows run along world y
      size: [1.30, 1.58]           # m: the panel's footprint
      step: [25 mm, 10 mm]         # 25 mm between rows, 10 mm between readings
      max_distance: 2.0
  orientation: interpolated
  crease_angle: 30 deg
  standoff: 5 mm
  back_faces: skip
  order: zigzag
