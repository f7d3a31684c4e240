# An --env file (EnvConfig fields) that gives a trained policy the rudder throughout, as it was trained: the transit
# autopilot off (docs/model.md, "Steering outside the action area"). The figures marked "the policy's rudder
# throughout" in policies/README.md and docs/benchmarks.md come from commands with --env configs/policy_rudder.yaml.
transit_autopilot: false
