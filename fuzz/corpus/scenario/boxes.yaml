# The paper's Fig. 11: boxes thrown at the trunk from several directions, one
# after another (heading is the box's direction of travel; the last, nearly
# sideways, is slower: sideways is the robot's weakest direction). The robot takes a
# step backward after the first, and absorbs the others.
sim_time: 9
boxes:
  - {time: 1.0, mass: 3, size: [0.25, 0.25, 0.25], speed: 5, heading_deg: 180, height: 1.1}
  - {time: 3.5, mass: 3, size: [0.25, 0.25, 0.25], speed: 5, heading_deg: 200, height: 1.1}
  - {time: 6.0, mass: 3, size: [0.25, 0.25, 0.25], speed: 4, heading_deg: 60, height: 1.1}
