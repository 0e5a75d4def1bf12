# A simulated eddy-current scan of three defects on the panel, fused into
# the NDE image. Run (from the checkout), the whole chain into one folder:
#   build/nde5d run examples/scan/job.yaml --out out/scan
# or stage by stage (fuse given the logs of a real scan the same way):
#   build/nde5d plan --job examples/scan/job.yaml --out out/scan-steps/plan
#   build/nde5d simulate --job examples/scan/job.yaml --toolpath out/scan-steps/plan/toolpath.csv --out out/scan-steps/sim
#   build/nde5d fuse --job examples/scan/job.yaml --toolpath out/scan-steps/plan/toolpath.csv \
#       --poses out/scan-steps/sim/poses.csv --readings out/scan-steps/sim/readings.csv --out out/scan-steps/image
mesh:
  path: ../panel/panel.ply
plan:
  approaches:
    - origin: [-0.668, 0.0, 1.0]   # above the panel's crown
      look_at: [-0.668, 0.0, 0.0]
      up: [0, 1, 0]
      size: [0.10, 0.12]           # a 100 mm x 120 mm region
      step: [3 mm, 1 mm]           # rows 3 mm apart, a reading every 1 mm
      max_distance: 2.0
  standoff: 5 mm
  order: zigzag
robot:                             # the cell's arm: the simulator times each move by it
  model: arcmate100ib
  base: {xyz: [-1.6, 0.0, -0.3]}
  tool: {xyz: [0, 0, 0.15]}
  joint_speed_scale: 0.5           # joint moves at half the joints' limits
simulate:
  scan_speed: 50 mm/s
  reading_rate: 1 kHz
  pose_rate: 250 Hz
  clock_offset: 37 ms              # the instrument's clock runs 37 ms ahead
  defects:
    - {type: flat_bottom_hole, at: [-0.69, -0.03, 0.22], diameter: 6 mm, depth: 2 mm}
    - {type: delamination, at: [-0.65, 0.02, 0.22], diameter: 10 mm, width: 5 mm, depth: 1 mm}
    - {type: crack, at: [-0.64, -0.03, 0.22], length: 15 mm, direction: [1, 1, 0], depth: 0 mm}
fuse:                              # the logs: simulate's in nde5d run, --poses/--readings in nde5d fuse
  value: ec_amp
  clock_offset: estimate           # from the trigger column's edges
  standoff: 5 mm
  standoff_tolerance: 2 mm
  footprint: 2 mm
