# A 10 M-step fine-tune of policies/ppo_gru.pt (docs/experiments.md, "Typed at the onset of risk"):
# finetune_colregs_onset.yaml at Table 2's learning rate, 3e-4 annealed to 0 over the 10 M steps, one torch thread:
# can training under the judge's encounter types move Rule 14 at all?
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
  learning_rate: 0.0003
  lr_anneal_steps:
  - 104005632
  - 114005632
  bound_coef: 1.0
  threads: 1
