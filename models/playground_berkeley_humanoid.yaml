# Berkeley Humanoid as MuJoCo Playground trains it: Menagerie's with only its feet colliding, one
# box each, with the floor (pip install 'mstep[menagerie]' brings it). Its position servos become
# torque motors. Its sole boxes are pitched 10° in qpos0 (level only in its `home` keyframe):
# mstep lays their bottom faces flat in the standing pose it computes, so no keyframe is named.
mjcf: playground:berkeley_humanoid/xmls/scene_mjx_feetonly_flat_terrain.xml
pelvis: torso
trunk: torso
feet:
  left: {body: ll_faa}
  right: {body: lr_faa}
# Menagerie's Berkeley's gain of its own: a foot off the ground supports nothing, and that foot
# takes the next step (docs/robots.md, the Berkeley Humanoid).
controller:
  stepping.loose_foot_steps: true
