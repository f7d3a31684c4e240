# Run F: between runs D (imitation_coef 50) and E (5), imitation_coef 15. A 10 M-step fine-tune of policies/ppo_gru.pt
# in which the learning own ship steers itself in transit (no TS in its action area, its track clear of land) and is
# taught there the rudder the transit autopilot would give (transit_autopilot_learning: teach, DAgger's expert;
# imitation_coef 15), so that with transit_autopilot false it holds its own course until an encounter begins and comes
# back to it from where its own rudder took it (docs/experiments.md, "The policy's own transit"). A quarter of the
# waters open water (open_share), where the Table 3 encounters lie. The tenth stage's recipe
# (experiments/ppo_gru/10_route.yaml) otherwise, the learning rate 1e-4 annealed to 0 over the 10 M steps.
waters:
  goal: {min_nm: 1.5, max_nm: 8.0}
  generator: {os_goal: {min_nm: 2.0, max_nm: 8.0}, os_waypoints: true}
  new_ships: true
  open_share: 0.25
  env:
    rewards: {r_collision: -6000.0, land_clearance_nm: 0.25, zeta_land: -20.0}
    contacts: true
    transit_autopilot_learning: teach
learner:
  gamma: 0.99
  learning_rate: 1.0e-4
  lr_anneal_steps: [104005632, 114005632]
  bound_coef: 1.0
  imitation_coef: 15.0
  threads: 1
