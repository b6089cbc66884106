# Quiet standing of Menagerie's Unitree G1 with its hands (pip install 'mstep[menagerie]'): no push.
robot: ../models/unitree_g1_hands.yaml
sim_time: 10
