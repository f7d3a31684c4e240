# The seventh stage of policies/ppo_gru.pt (experiments/ppo_gru/train.sh), resuming the 48 M-step run: the settings of
# 06_caution.yaml with the discount γ_D raised from Table 2's 0.96 to 0.99 (a horizon of 100 decision steps,
# about 8 minutes, instead of 25; docs/model.md, "Discount in the last stages"), the learning rate again lowered
# linearly from 1e-4 to 0 over the stage's 8 M steps.
waters:
  goal: {min_nm: 1.5, max_nm: 8.0}
  generator: {os_goal: {min_nm: 2.0, max_nm: 8.0}}
  # the environment's rules these policies were trained under (policies/README.md)
  env: {rewards: {r_collision: -6000.0}, speed_authority: action_area, encounter: {course_window_s: 0}}
learner:
  gamma: 0.99
  learning_rate: 1.0e-4
  lr_anneal_steps: [48005120, 56000512]
  bound_coef: 1.0
