# Quiet standing of Booster T1 as MuJoCo Playground trains it (pip install 'mstep[menagerie]'): no push.
robot: ../models/playground_t1.yaml
sim_time: 10
