# A forward push at the trunk, 150 N for 0.5 s, with the paper's reactive swing: compare
# capture_point_150.yaml, the same push with capture-point stepping.
sim_time: 5
pushes:
  - {time: 1.0, duration: 0.5, force: 150, heading_deg: 0}
