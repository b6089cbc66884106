# Booster T1 as MuJoCo Playground trains it: Menagerie's T1 with only its feet colliding (four
# spheres each) with the floor (pip install 'mstep[menagerie]' brings it). Its position servos
# become torque motors; the soles are found from the feet's spheres; the standing pose is
# computed.
mjcf: playground:t1/xmls/scene_mjx_feetonly_flat_terrain.xml
pelvis: Trunk
trunk: Trunk
feet:
  left: {body: left_foot_link}
  right: {body: right_foot_link}
# Its own gains, as `mstep tune` chose them from this description without them (README, "Bring
# your own humanoid"): 119 of the 160 tuning pushes recovered against 83, 97 of the 176 held
# out against 91. On the 8-heading sweep (from 1.0 s, 1.17 s and 1.27 s, 10 N to 140 N) forward
# 110 N (Δv 1.74 m/s) against 50 N, 235 of 336 against 172.
controller:
  stepping.landing_depth: 0.094
  tasks.momentum_constraint: false
  tasks.momentum_weight: 300
  stepping.crossover_hold: true
  stepping.lift_time_from_clearance: true
  stepping.lift_unloading: 0.1
