# Apptronik Apollo from MuJoCo Menagerie: pip install 'mstep[menagerie]' (scripts/setup.sh does).
# Its scene.xml, not apptronik_apollo.xml: the feet collide only by the scene's <contact><pair>s
# with its floor, from which mstep also finds the soles. Its servos become torque motors; the
# standing pose is computed. The scene's 5 ms step is replaced: the controller ticks once a step.
mjcf: menagerie:apptronik_apollo/scene.xml
pelvis: base_link
trunk: torso_link
feet:
  left: {body: l_foot_link}
  right: {body: r_foot_link}
timestep: 0.002
# Gains of its own, on top of any gains file: while stepping, the CoM held at the height of
# straight legs reaching across the stride (the paper holds the current height), not lowered to
# 0.85 of the leg's length; and its joints' friction (frictionloss up to 21 N m) compensated in the
# torques, without which a joint the plan moves slowly stays stuck; and the H1's and T1's landing
# depth, with which a landing on its straight support leg comes down at once instead of hovering;
# and, as the T1, the lift's time-out counted from the sole's clearance: its heavy legs lift a
# sole slowly, and a lift timed from lift-off ended with the sole 1.7 cm up, to be landed from
# there along the floor (forward 165 N against 150 N) (README, "Bring your own humanoid").
controller:
  stepping.leg_use: 1.0
  tasks.friction_velocity: 0.05
  stepping.landing_depth: 0.094
  stepping.lift_time_from_clearance: true
