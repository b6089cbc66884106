# Unitree H1 as MuJoCo Playground trains it: Menagerie's H1 with only its feet colliding (three
# capsules each) with the floor, at a 4 ms step (pip install 'mstep[menagerie]' brings it).
# Its position servos become torque motors; the soles are found from the feet's capsules; the
# standing pose is computed (its `home` keyframe is not used).
mjcf: playground:h1/xmls/scene_mjx_feetonly.xml
pelvis: pelvis
trunk: torso_link
feet:
  left: {body: left_ankle_link}
  right: {body: right_ankle_link}
# The H1's own gains (models/unitree_h1.yaml says why): without them it recovers 104 of its 336
# sweep pushes (forward 40 N, as standing), with them 178.
controller:
  stepping.landing_depth: 0.094
  tasks.momentum_constraint: false
  tasks.momentum_weight: 300
