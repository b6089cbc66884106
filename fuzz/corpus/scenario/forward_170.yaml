# The paper's Fig. 9b: forward push at the trunk, 170 N for 0.5 s.
sim_time: 5
pushes:
  - {time: 1.0, duration: 0.5, force: 170, heading_deg: 0}
