# Quiet standing of Menagerie's Booster T1 (pip install 'mstep[menagerie]'): no push.
robot: ../models/booster_t1.yaml
sim_time: 10
