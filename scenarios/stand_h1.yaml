# Quiet standing of Menagerie's Unitree H1 (pip install 'mstep[menagerie]'): no push.
robot: ../models/unitree_h1.yaml
sim_time: 10
