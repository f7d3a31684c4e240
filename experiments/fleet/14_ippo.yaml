# A fourth fleet stage (docs/experiments.md, "Every ship learning: IPPO and MAPPO"), resuming the third
# (13_ippo.yaml) for 30 M more agent-steps with its waters and share, the learning rate again 1e-4 annealed to 0:
# the share of ship-episodes ending in a collision or grounding was still falling at the third's end.
waters:
  goal: {min_nm: 1.5, max_nm: 8.0}
  generator: {os_goal: {min_nm: 2.0, max_nm: 8.0}, os_waypoints: true}
  new_ships: true
  env: {rewards: {r_collision: -6000.0, land_clearance_nm: 0.25, zeta_land: -20.0}, contacts: true}
  agents: all
  learned_share: 0.75
  scripted: constant
learner:
  gamma: 0.99
  learning_rate: 1.0e-4
  lr_anneal_steps: [164168448, 194168448]
  bound_coef: 1.0
  threads: 1
