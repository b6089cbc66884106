# Quiet standing of Unitree H1 as MuJoCo Playground trains it (pip install 'mstep[menagerie]'): no push.
robot: ../models/playground_h1.yaml
sim_time: 10
