# Robotis OP3 from MuJoCo Menagerie: pip install 'mstep[menagerie]' (scripts/setup.sh does).
# A 3.15 kg, 0.5 m humanoid: its position servos become torque motors at their force ranges;
# the soles are found from the feet's collision boxes; the standing pose is computed.
mjcf: menagerie:robotis_op3/op3.xml
pelvis: body_link
trunk: body_link
feet:
  left: {body: l_ank_roll_link}
  right: {body: r_ank_roll_link}
