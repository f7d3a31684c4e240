# A 5 M-step fine-tune of policies/ppo_gru.pt with the course authority on (docs/experiments.md, "The course
# authority"): finetune_colregs.yaml's recipe (stage 10's, the env's COLREGs judgement brought to the judge's reading,
# Eq. 20's γ five times Table 2's), the learning rate 1e-4 annealed to 0 over the 5 M steps, one torch thread.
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
    course_authority:
      enabled: true
learner:
  gamma: 0.99
  learning_rate: 0.0001
  lr_anneal_steps:
  - 104005632
  - 109019136
  bound_coef: 1.0
  threads: 1
