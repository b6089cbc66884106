# Capture-point stepping, for comparison with the paper's swing (README, "Switches beyond the
# paper"): the same 150 N forward push for 0.5 s, each step timed to come down 0.2 s after it
# lifts, on the capture point predicted for that instant. Watch the two side by side:
#   build/mstep view scenarios/capture_point_150.yaml
#   build/mstep view scenarios/forward_150.yaml
sim_time: 5
pushes:
  - {time: 1.0, duration: 0.5, force: 150, heading_deg: 0}
gains:
  stepping.swing_timing: timed
  stepping.target_indicator: capture_point
  stepping.side_step: true
