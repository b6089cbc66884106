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
# needs (README, "Bring your own humanoid"), measured with it, not tuned for it; and the lift's
# time-out counted from the sole's clearance, since its weak knees lift a sole slowly off the
# floor (forward 100 N against 70 N).
controller:
  stepping.landing_depth: 0.094
  stepping.lift_time_from_clearance: true
