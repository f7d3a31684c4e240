# The fourth stage of policies/ppo_gru.pt (experiments/ppo_gru/train.sh), resuming the 25 M-step run: the same
# training waters with goals up to 8 nm off instead of 4-5 nm, so that the policy meets goals as far away as Table 6's
# (8.9 nm behind a peninsula).
waters:
  goal: {min_nm: 1.5, max_nm: 8.0}
  generator: {os_goal: {min_nm: 2.0, max_nm: 8.0}}
  # the environment's rules these policies were trained under (policies/README.md)
  env: {speed_authority: action_area, encounter: {course_window_s: 0}}
