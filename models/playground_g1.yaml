# Unitree G1 as MuJoCo Playground trains it: Menagerie's G1 with only its feet colliding (one box
# each) with the floor, and its scene's floor (pip install 'mstep[menagerie]' brings both).
# Its position servos become torque motors; the sole is found from the foot's box; the standing
# pose is computed. The legs pass through each other here, as in Playground.
mjcf: playground:g1/xmls/scene_mjx_feetonly_flat_terrain.xml
pelvis: pelvis
trunk: torso_link
feet:
  left: {body: left_ankle_roll_link}
  right: {body: right_ankle_roll_link}
