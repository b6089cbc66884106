# The demo: a standing robot pushed forward at the trunk, 80 N for 0.5 s.
# Postural balance alone falls at this push; the robot takes one step and
# comes to rest. (The paper's own 120 N and 170 N pushes are in
# forward_120.yaml and forward_170.yaml.)
sim_time: 5
pushes:
  - {time: 1.0, duration: 0.5, force: 80, heading_deg: 0}
