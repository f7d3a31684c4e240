# A 5 M-step fine-tune of policies/ppo_gru.pt (docs/experiments.md, "No risk, no duty, by the held motion"): stage 10's
# recipe (experiments/ppo_gru/10_route.yaml) with an encounter's no-risk exemption read from the motion the ship held
# when it began (`encounter: {risk_motion: held}`), the learning rate 1e-4 annealed to 0, one torch thread.
waters:
  goal:
    min_nm: 1.5
    max_nm: 8.0
  generator:
    os_goal:
      min_nm: 2.0
      max_nm: 8.0
    os_waypoints: true
  new_ships: true
  env:
    rewards:
      r_collision: -6000.0
      land_clearance_nm: 0.25
      zeta_land: -20.0
    contacts: true
    encounter:
      risk_motion: held
learner:
  gamma: 0.99
  learning_rate: 0.0001
  lr_anneal_steps:
  - 104005632
  - 109019136
  bound_coef: 1.0
  threads: 1
