# Unitree G1 (29 dof) with its three-fingered Dex3 hands (43 motors) from MuJoCo Menagerie:
# pip install 'mstep[menagerie]' (scripts/setup.sh does). As models/unitree_g1.yaml, on
# Menagerie's g1_with_hands.xml: the fingers' servos become motors too (1.4 N m to 2.45 N m),
# and postural balance holds them, with the arms, to the standing pose.
mjcf: menagerie:unitree_g1/g1_with_hands.xml
pelvis: pelvis
trunk: torso_link
feet:
  left: {body: left_ankle_roll_link}
  right: {body: right_ankle_roll_link}
controller:
  # The G1's own gains (models/unitree_g1.yaml says what each does).
  stepping.crossover_hold: true
  stepping.crossover_reach: 1.0
