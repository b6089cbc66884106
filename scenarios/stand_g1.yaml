# Quiet standing of Menagerie's Unitree G1 (pip install 'mstep[menagerie]'): no push.
robot: ../models/unitree_g1.yaml
sim_time: 10
