# Quiet standing of Menagerie's Robotis OP3 (pip install 'mstep[menagerie]'): no push.
robot: ../models/robotis_op3.yaml
sim_time: 10
