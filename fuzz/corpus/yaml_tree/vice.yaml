# The whole chain on a curved car-body panel on a table beside a vice (the
# thesis' vice test): captured by the virtual D435 from six flange poses
# (with a hand-eye error in the poses), reconstructed, planned with two
# approaches, linked around the vice, certified, solved on a Fanuc ARC Mate
# 100iB, posted as its TP program, scanned in simulation over three
# defects, fused into the NDE image, and drawn (scene.html, report.md).
# Run: build/nde5d run examples/vice/job.yaml --out out/vice
# The capture and meshes come from build/tests/make_vice_capture examples/vice.
reconstruct:
  capture: capture
  reference: truth.ply             # the true part: report.json's accuracy
plan:                              # no mesh: the reconstruction is planned on
  approaches:
    - origin: [0.0, -0.045, 0.6]   # the lower level, the ramp included, from above
      look_at: [0.0, -0.045, 0.0]
      up: [0, 1, 0]
      size: [0.34, 0.15]           # x, y: y up to 15 mm short of the step's wall
      step: [6 mm, 2 mm]           # rows 6 mm apart, a reading every 2 mm
    - origin: [0.0, 0.35, 0.55]    # the top of the honeycomb step, from the side it rises to
      look_at: [0.0, 0.095, 0.045]
      up: [0, 0, 1]
      size: [0.34, 0.06]
      step: [6 mm, 2 mm]
  standoff: 5 mm
obstacles:
  - path: fixtures.ply             # the table and the vice
motion:
  probe: {radius: 6 mm, length: 120 mm}   # an eddy-current pencil probe on the flange
  clearance: 3 mm
  lead: 20 mm
  retract_height: 60 mm
  home: {xyz: [-0.3, 0.0, 0.45], rotation: {rxyz: [180 deg, 0, 0]}}
robot:
  model: arcmate100ib
  base: {xyz: [-0.95, 0.0, -0.25]}  # base_link in the part's frame
  tool: {xyz: [0, 0, 0.15]}         # probe TCP 150 mm out of the flange
  scan_speed: 50 mm/s
post:
  format: fanuc-ls
  program: VICE_EC
  speed: 50 mm/s
  digital_output: 1
simulate:
  scan_speed: 50 mm/s
  reading_rate: 500 Hz
  pose_rate: 250 Hz
  clock_offset: 37 ms
  defects:
    - {type: flat_bottom_hole, at: [-0.12, -0.06, 0.03], diameter: 6 mm, depth: 2 mm}
    - {type: delamination, at: [0.06, -0.02, 0.04], diameter: 10 mm, width: 5 mm, depth: 1 mm}
    - {type: crack, at: [0.0, 0.095, 0.06], length: 15 mm, direction: [1, 1, 0], depth: 0 mm}
fuse:
  value: ec_amp
  clock_offset: estimate
  footprint: 3 mm
