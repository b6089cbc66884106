# Robot description read by mstep: which bodies are which, sole geometry, upper body.
mjcf: humanoid56.xml          # path relative to this file
default_pose_key: stand       # MJCF keyframe holding the default standing pose
pelvis: pelvis
trunk: chest                  # body that pushes are applied to by default
feet:
  left:
    body: foot_left
    sole_center: [0.05, 0.0, -0.0585]   # centre of the sole's bottom face, in the foot body's frame (m)
    sole_size: [0.22, 0.09]             # length (x) and width (y) of the sole rectangle (m)
  right:
    body: foot_right
    sole_center: [0.05, 0.0, -0.0585]
    sole_size: [0.22, 0.09]
upper_body_joints: [waist, chest, neck, shoulder_left, elbow_left, wrist_left, shoulder_right, elbow_right, wrist_right]
