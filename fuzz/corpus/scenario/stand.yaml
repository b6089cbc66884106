# Quiet standing: no push.
sim_time: 10
