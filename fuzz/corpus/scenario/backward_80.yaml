# Backward push at the trunk, 80 N for 0.5 s: a backward step.
sim_time: 5
pushes:
  - {time: 1.0, duration: 0.5, force: 80, heading_deg: 180}
