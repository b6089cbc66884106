# Booster T1 from MuJoCo Menagerie: pip install 'mstep[menagerie]' (scripts/setup.sh does).
# Its position servos become torque motors at their force ranges; the soles are found from the
# feet's collision boxes; the standing pose is computed; a floor is added (t1.xml has none).
# The trunk is the body the free joint carries (T1 has a waist joint below it, to the hips).
mjcf: menagerie:booster_t1/t1.xml
pelvis: Trunk
trunk: Trunk
feet:
  left: {body: left_foot_link}
  right: {body: right_foot_link}
# Gains of its own, on top of any gains file: the H1's deeper landing, which the T1 also
# needs (README, "Bring your own humanoid"). Measured with it, not tuned for it.
controller:
  stepping.landing_depth: 0.094
