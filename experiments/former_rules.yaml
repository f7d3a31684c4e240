# The environment's rules before 2026-12-15, which every shipped policy and the Fig. 8 runs were trained under
# (policies/README.md): the speed released whenever a TS is in the action area, the encounters judged by the heading
# itself. The first three stages of ppo_gru.pt and the Fig. 8 runs take this file as their --config
# (experiments/ppo_gru/train.sh, experiments/baselines/train.sh); the fourth to seventh stages' files hold the same two
# settings.
waters:
  env: {speed_authority: action_area, encounter: {course_window_s: 0}}
learner: {}
