# The fifth stage of policies/ppo_gru.pt (experiments/ppo_gru/train.sh), resuming the 28 M-step run: the long goals of
# 04_finetune.yaml, the action bound on (docs/model.md, "Action bound": the speed mean had left the action box
# and sat at 20 kn), and the learning rate lowered linearly from 3e-4 to 0 over the stage's 12 M steps.
waters:
  goal: {min_nm: 1.5, max_nm: 8.0}
  generator: {os_goal: {min_nm: 2.0, max_nm: 8.0}}
  # the environment's rules these policies were trained under (policies/README.md)
  env: {speed_authority: action_area, encounter: {course_window_s: 0}}
learner:
  lr_anneal_steps: [28016640, 40009728]
  bound_coef: 1.0
