# Berkeley Humanoid from MuJoCo Menagerie: pip install 'mstep[menagerie]' (scripts/setup.sh does).
# Legs only, 12 joints; its position servos become torque motors at their force ranges; the
# soles are found from the feet's collision boxes; a floor is added.
mjcf: menagerie:berkeley_humanoid/berkeley_humanoid.xml
pelvis: torso
trunk: torso
feet:
  left: {body: ll_faa}
  right: {body: lr_faa}
# Its `home` keyframe stands with the CoM 2.1 cm behind the soles' middle; the standing pose
# is computed from it instead (mstep stand-pose), with the soles found in that pose.
stand_pose: berkeley_humanoid_stand.yaml
