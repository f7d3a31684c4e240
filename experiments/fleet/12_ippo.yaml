# The second fleet stage (experiments/fleet/train.sh), resuming the first (11_ippo.yaml) with its settings for
# 20 M more agent-steps, the learning rate again 1e-4 annealed to 0.
waters:
  goal: {min_nm: 1.5, max_nm: 8.0}
  generator: {os_goal: {min_nm: 2.0, max_nm: 8.0}, os_waypoints: true}
  new_ships: true
  env: {rewards: {r_collision: -6000.0, land_clearance_nm: 0.25, zeta_land: -20.0}, contacts: true}
  agents: all
  learned_share: 0.5
  scripted: constant
learner:
  gamma: 0.99
  learning_rate: 1.0e-4
  lr_anneal_steps: [114108160, 134108160]
  bound_coef: 1.0
  threads: 1
