waters:
  n_envs: 256
  ts_counts:
  - 1
  - 2
  - 3
  - 4
  - 5
  - 6
learner:
  threads: 1
