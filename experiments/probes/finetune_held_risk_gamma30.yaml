# experiments/probes/finetune_held_risk.yaml with Eq. 20's weight γ five times Table 2's (30 per nm against 6):
# the COLREGs term paid, and charged, per step in an encounter outweighs the progress one (docs/experiments.md, "No
# risk, no duty, by the held motion").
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
learner:
  gamma: 0.99
  learning_rate: 0.0001
  lr_anneal_steps:
  - 104005632
  - 109019136
  bound_coef: 1.0
  threads: 1
