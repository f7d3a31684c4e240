# The eighth stage of policies/ppo_gru.pt (experiments/ppo_gru/train.sh), resuming the 56 M-step run after
# `marine-marl checkpoint add-contacts` has widened its network: the policy now sees the radar contacts (docs/model.md,
# "Radar contacts"), every episode starts from a fresh placement of its ships (docs/model.md, "Episode starts"), under
# the environment's current rules; the seventh stage's settings otherwise, the learning rate lowered linearly from 1e-4
# to 0 over the stage's 16 M steps.
waters:
  goal: {min_nm: 1.5, max_nm: 8.0}
  generator: {os_goal: {min_nm: 2.0, max_nm: 8.0}}
  new_ships: true
  env: {rewards: {r_collision: -6000.0}, contacts: true}
learner:
  gamma: 0.99
  learning_rate: 1.0e-4
  lr_anneal_steps: [56000512, 72000000]
  bound_coef: 1.0
