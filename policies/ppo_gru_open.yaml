# An eleventh leg of policies/ppo_gru.pt, resuming the tenth: the tenth leg's settings with a quarter of the
# training waters open water (docs/model.md, "Open-water training waters"), since the Table 3 encounters are in
# open water and every generated water has land; the learning rate lowered linearly from 1e-4 to 0 over 16 M steps.
waters:
  goal: {min_nm: 1.5, max_nm: 8.0}
  generator: {os_goal: {min_nm: 2.0, max_nm: 8.0}, os_waypoints: true}
  new_ships: true
  open_share: 0.25
  env: {rewards: {r_collision: -6000.0, land_clearance_nm: 0.25, zeta_land: -20.0}, contacts: true}
learner:
  gamma: 0.99
  learning_rate: 1.0e-4
  lr_anneal_steps: [104005632, 120000000]
  bound_coef: 1.0
