# Unitree G1 (29 dof) from MuJoCo Menagerie: pip install 'mstep[menagerie]' (scripts/setup.sh does).
# Its position servos become torque motors at the joints' actuatorfrcrange; the soles are found
# from the feet's collision spheres; the standing pose is computed (knees bent by knee_bend).
mjcf: menagerie:unitree_g1/g1.xml
pelvis: pelvis
trunk: torso_link
feet:
  left: {body: left_ankle_roll_link}
  right: {body: right_ankle_roll_link}
controller:
  # A sideways step that has become a crossover stays one (the compass: 213 of 384 against 203;
  # to the right 60 N against 50 N).
  stepping.crossover_hold: true
  # A crossover lands at most one stance width across the support foot (sideways 70 N either way
  # against 60 N; the compass 210 of 384 against 213; held out 80°, 100°, 260°, 280°:
  # 70 to 80 N against 50 to 70 N).
  stepping.crossover_reach: 1.0
