mjcf: humanoid56.xml
pelvis: pelvis
trunk: chest
knee_bend: 0.25
timestep: 0.001
feet: {left: {bodies: [foot_left]}, right: {body: foot_right}}
