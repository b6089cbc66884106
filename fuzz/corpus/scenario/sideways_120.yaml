# Push to the robot's left at the trunk, 120 N for 0.5 s. The right foot, the
# one farther from s_des, crosses over round the left foot and lands beyond it;
# the left foot then steps out from behind it.
sim_time: 6
pushes:
  - {time: 1.0, duration: 0.5, force: 120, heading_deg: 90}
