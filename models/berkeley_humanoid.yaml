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
# Gains of its own, over any gains file. After a step its straight rear leg no longer reaches
# the ground, and its ankles (roll ±5 N m) cannot hold it on the front foot alone: a foot off
# the ground supports nothing, and that foot takes the next step.
controller:
  stepping.loose_foot_steps: true
