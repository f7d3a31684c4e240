# A 5 M-step fine-tune of policies/ppo_gru.pt (docs/experiments.md, "No risk, no duty, by the held motion"):
# experiments/probes/finetune_colregs_breach.yaml with half the TSs of the training waters `colregs` (giving way
# when the rules tell them to) instead of all `constant`, so that a stand-on ship that holds on meets a give-way ship
# that acts; 5 M steps, the learning rate 1e-4 annealed to 0, one torch thread.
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
learner:
  gamma: 0.99
  learning_rate: 0.0001
  lr_anneal_steps:
  - 104005632
  - 109019136
  bound_coef: 1.0
  threads: 1
