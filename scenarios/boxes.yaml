# The paper's Fig. 11: boxes thrown at the trunk from several directions, one
# after another (heading is the box's direction of travel).
sim_time: 8
boxes:
  - {time: 1.0, mass: 4, size: [0.25, 0.25, 0.25], speed: 6, heading_deg: 180, height: 1.1}
  - {time: 3.0, mass: 4, size: [0.25, 0.25, 0.25], speed: 6, heading_deg: 200, height: 1.1}
  - {time: 5.0, mass: 3, size: [0.25, 0.25, 0.25], speed: 6, heading_deg: 60, height: 1.1}
