sim_time: 2
pushes:
  - {time: 1.0, duration: 0.5, force: 100, heading_deg: 30}
gains: {stepping.alpha: 0.4, tasks.torque_limits: true, momentum.gamma_kd: [6, 6, 6]}
