# Postural balance only: 40 N for 0.2 s forward, absorbed in place.
sim_time: 4
pushes:
  - {time: 1.0, duration: 0.2, force: 40, heading_deg: 0}
options: {stepping: false}
