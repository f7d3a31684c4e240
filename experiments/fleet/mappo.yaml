# 11_ippo.yaml with MAPPO's centralised critic, for the comparison (docs/experiments.md, "Every ship learning: IPPO
# and MAPPO"). Every ship learns, from policies/ppo_gru.pt: stage 10's
# recipe (experiments/ppo_gru/10_route.yaml) with each ship of every training water drawn at each episode start to be
# the policy's with probability 0.5 (at least one per water), the others holding their course (`constant`); one
# shared policy whose critic also sees each ship's state (MAPPO: `marine-marl checkpoint central-critic` first).
# 10 M agent-steps, the learning rate 1e-4 annealed to 0.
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
  lr_anneal_steps: [104005632, 114005632]
  bound_coef: 1.0
  threads: 1
  critic: central
