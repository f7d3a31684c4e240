# The sixth stage of policies/ppo_gru.pt (experiments/ppo_gru/train.sh), resuming the 40 M-step run: the settings of
# 05_settle.yaml, a collision three times as costly as Table 2's (-6000 instead of -2000, docs/experiments.md,
# "Stages 6 and 7"), and a learning rate lowered linearly from 1e-4 to 0 over the stage's 8 M steps.
waters:
  goal: {min_nm: 1.5, max_nm: 8.0}
  generator: {os_goal: {min_nm: 2.0, max_nm: 8.0}}
  # the environment's rules these policies were trained under (policies/README.md)
  env: {rewards: {r_collision: -6000.0}, speed_authority: action_area, encounter: {course_window_s: 0}}
learner:
  learning_rate: 1.0e-4
  lr_anneal_steps: [40009728, 48005120]
  bound_coef: 1.0
