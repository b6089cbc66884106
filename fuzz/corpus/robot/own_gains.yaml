mjcf: humanoid56.xml
default_pose_key: stand
pelvis: pelvis
trunk: chest
feet: {left: {body: foot_left, sole_size: [0.2, 0.1]}, right: {body: foot_right, sole_size: [0.2, 0.1]}}
controller: {stepping.landing_depth: 0.094, momentum.gamma_kd: [6, 6, 6]}
