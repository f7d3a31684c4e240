# A 5 M-step fine-tune of policies/ppo_gru.pt (docs/experiments.md, "Typed at the onset of risk"):
# finetune_colregs_give_way.yaml with the env's encounters typed as the judge types them, by the geometry when risk
# of collision first arose (encounter: {classify_at: risk}); the learning rate 1e-4 annealed to 0, one torch thread.
waters:
  goal:
    min_nm: 1.5
    max_nm: 8.0
  generator:
    os_goal:
      min_nm: 2.0
      max_nm: 8.0
    os_waypoints: true
    ts_controllers:
      constant: 0.5
      colregs: 0.5
  new_ships: true
  env:
    rewards:
      r_collision: -6000.0
      land_clearance_nm: 0.25
      zeta_land: -20.0
      gamma_violation: 30.0
    contacts: true
    encounter:
      risk_motion: held
      stand_on_late_tcpa_s: 180.0
      classify_at: risk
learner:
  gamma: 0.99
  learning_rate: 0.0001
  lr_anneal_steps:
  - 104005632
  - 109019136
  bound_coef: 1.0
  threads: 1
