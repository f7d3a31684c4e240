# A 10 M-step fine-tune of policies/ppo_gru.pt (docs/experiments.md, "No risk, no duty, by the held motion"): stage
# 10's recipe (experiments/ppo_gru/10_route.yaml) with the env's COLREGs judgement brought to the judge's reading
# (the no-risk exemption of the held motion, a stand-on ship free to act 3 min before the CPA) and Eq. 20's weight γ
# five times Table 2's; the learning rate 1e-4 annealed to 0, one torch thread.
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
      gamma: 30.0
    contacts: true
    encounter:
      risk_motion: held
      stand_on_late_tcpa_s: 180.0
learner:
  gamma: 0.99
  learning_rate: 0.0001
  lr_anneal_steps:
  - 104005632
  - 114005632
  bound_coef: 1.0
  threads: 1
