# The paper's Fig. 9a: forward push at the trunk, 120 N for 0.5 s.
sim_time: 5
pushes:
  - {time: 1.0, duration: 0.5, force: 120, heading_deg: 0}
