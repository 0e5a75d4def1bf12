# The whole chain on the REACH car-hood panel (../panel/panel.ply) lying on a
# table: plan a 0.5 m x 0.6 m region, link it into a safe robot path, certify
# it against the part and the table, solve it for a Fanuc ARC Mate 100iB
# standing at the end of the table, and write the Fanuc TP program.
# Run: nde5d run examples/cell/job.yaml --out out/cell
mesh:
  path: ../panel/panel.ply
plan:
  approaches:
    - origin: [-0.668, 0.0, 1.0]
      look_at: [-0.668, 0.0, 0.0]
      up: [0, 1, 0]
      size: [0.5, 0.6]             # m
      step: [25 mm, 10 mm]         # between rows, between readings
  standoff: 5 mm
obstacles:
  - path: table.ply
motion:
  probe: {radius: 10 mm, length: 150 mm}   # an immersion UT probe body on the flange
  clearance: 5 mm
  lead: 20 mm
  retract_height: 50 mm
  home: {xyz: [-0.9, 0.0, 0.6], rotation: {rxyz: [180 deg, 0, 0]}}
  workspace: {box: {min: [-1.6, -1.0, 0.0], max: [0.2, 1.0, 1.2]}}
robot:
  model: arcmate100ib
  base: {xyz: [-1.6, 0.0, -0.3]}           # base_link in the part's frame
  tool: {xyz: [0, 0, 0.15]}                # probe TCP 150 mm out of the flange
  scan_speed: 50 mm/s
post:
  format: fanuc-ls
  program: PANEL_UT
  speed: 50 mm/s
  digital_output: 1                        # on while the probe scans a row
