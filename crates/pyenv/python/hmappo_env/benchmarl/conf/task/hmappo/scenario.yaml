defaults:
  - hmappo_scenario_config
  - _self_

# The scenario file (a path), required: task.config=configs/scenarios/n7-eve-corner-eps0.02.toml
config: null
# Who picks each slot's team: heuristic or random (a built-in rule; BenchMARL trains the AUVs).
central: heuristic
# heuristic: the policy's action is a residual on the heuristic's flight and power; none: from scratch.
prior: heuristic
# The env reads residual_scale x the policy's action: an untrained policy flies near the heuristic.
residual_scale: 0.1
# The AUVs' reward (its terms the scenario's reward fields, set in overrides) x reward_scale.
reward_scale: 0.1
# Scenario fields by name (the envs' keyword arguments): the energy price the TorchRL recipe was
# tuned at (0.3 in the paper's config), and the slot's eta paid to its team at the slot's end
# (w_eta x eta x 100 s: about 25 per AUV at the heuristic's eta, 2.5 after reward_scale; 0 in the
# paper's config): the low-level reward alone stops tracking eta near the heuristic's flight.
overrides:
  energy_price_per_kj: 0.45
  team_efficiency_bonus: 100.0
