# A backward push too strong for one step: 140 N for 0.5 s; several steps, then still.
sim_time: 6
pushes:
  - {time: 1.0, duration: 0.5, force: 140, heading_deg: 180}
