# Quiet standing of Berkeley Humanoid as MuJoCo Playground trains it (pip install 'mstep[menagerie]'): no push.
robot: ../models/playground_berkeley_humanoid.yaml
sim_time: 10
