plan:
  standoff: 5 mm
  standoff: 6 mm
