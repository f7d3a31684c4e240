# The ninth stage of policies/ppo_gru.pt (experiments/ppo_gru/train.sh), resuming the eighth: the eighth stage's settings
# plus a penalty for land nearer than 0.25 nm (docs/model.md, "Land clearance"), since with Eq. 21 alone the policy
# cut the corners of peninsulas at 0.15 nm and grounded on them; the learning rate lowered linearly from 1e-4 to 0
# over the stage's 16 M steps.
waters:
  goal: {min_nm: 1.5, max_nm: 8.0}
  generator: {os_goal: {min_nm: 2.0, max_nm: 8.0}}
  new_ships: true
  env: {rewards: {r_collision: -6000.0, land_clearance_nm: 0.25, zeta_land: -20.0}, contacts: true}
learner:
  gamma: 0.99
  learning_rate: 1.0e-4
  lr_anneal_steps: [72024064, 88000000]
  bound_coef: 1.0
