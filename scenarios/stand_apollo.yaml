# Quiet standing of Menagerie's Apptronik Apollo (pip install 'mstep[menagerie]'): no push.
robot: ../models/apptronik_apollo.yaml
sim_time: 10
