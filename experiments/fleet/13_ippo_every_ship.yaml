# A third fleet stage beside 13_ippo.yaml (docs/experiments.md, "Every ship learning: IPPO and MAPPO"), resuming
# policies/fleet_gru.pt (the second, 12_ippo.yaml) for 30 M more agent-steps, the learning rate again 1e-4 annealed
# to 0, with every ship of every water the policy's: every pair it meets is a pair of learning ships, as in the
# benchmark with every ship the policy's, and none holds a course regardless.
waters:
  goal: {min_nm: 1.5, max_nm: 8.0}
  generator: {os_goal: {min_nm: 2.0, max_nm: 8.0}, os_waypoints: true}
  new_ships: true
  env: {rewards: {r_collision: -6000.0, land_clearance_nm: 0.25, zeta_land: -20.0}, contacts: true}
  agents: all
  learned_share: 1.0
  scripted: constant
learner:
  gamma: 0.99
  learning_rate: 1.0e-4
  lr_anneal_steps: [134162432, 164162432]
  bound_coef: 1.0
  threads: 1
