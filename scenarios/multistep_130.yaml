# A backward push too strong for one step: 130 N for 0.5 s; two steps, then still.
sim_time: 6
pushes:
  - {time: 1.0, duration: 0.5, force: 130, heading_deg: 180}
