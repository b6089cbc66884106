# Unitree H1 from MuJoCo Menagerie: pip install 'mstep[menagerie]' (scripts/setup.sh does).
# The soles are found from the feet's collision capsules; the standing pose is computed (knees
# bent by knee_bend); a floor is added (h1.xml has none).
mjcf: menagerie:unitree_h1/h1.xml
pelvis: pelvis
trunk: torso_link
feet:
  left: {body: left_ankle_link}
  right: {body: right_ankle_link}
# Gains of its own, on top of any gains file: its legs stand nearly straight, so s_proj lies on
# the ground and the landing foot would come down to it too slowly; and its five-joint legs cannot
# move the CoM sideways with the feet flat, so the momentum rate is an objective, not a constraint
# that only the arms could meet (docs/robots.md, the H1).
controller:
  stepping.landing_depth: 0.094
  tasks.momentum_constraint: false
  tasks.momentum_weight: 300
