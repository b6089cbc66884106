momentum:
  gamma_lp: [1, 2, 3]
stepping:
  alpha: -1
