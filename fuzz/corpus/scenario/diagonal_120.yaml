# The paper's Fig. 10a: diagonal push (forward-left), 120 N for 0.5 s, with foot
# collision avoidance. Set options.collision_avoidance to false for Fig. 10b.
sim_time: 5
pushes:
  - {time: 1.0, duration: 0.5, force: 120, heading_deg: 45}
options: {collision_avoidance: true}
