# Push to the robot's left at the trunk, 70 N for 0.5 s.
sim_time: 5
pushes:
  - {time: 1.0, duration: 0.5, force: 70, heading_deg: 90}
