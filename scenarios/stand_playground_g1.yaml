# Quiet standing of Unitree G1 as MuJoCo Playground trains it (pip install 'mstep[menagerie]'): no push.
robot: ../models/playground_g1.yaml
sim_time: 10
