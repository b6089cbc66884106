# Quiet standing of Menagerie's Berkeley Humanoid (pip install 'mstep[menagerie]'): no push.
robot: ../models/berkeley_humanoid.yaml
sim_time: 10
