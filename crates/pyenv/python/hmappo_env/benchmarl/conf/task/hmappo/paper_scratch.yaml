defaults:
  - hmappo_paper_scratch_config
  - _self_

# The scenario file (a path); null is the paper's scenario, built into the package.
config: null
# Who picks each slot's team: heuristic or random (a built-in rule; BenchMARL trains the AUVs).
central: heuristic
# heuristic: the policy's action is a residual on the heuristic's flight and power; none: from scratch.
prior: none
# The env reads residual_scale x the policy's action: from scratch, the raw action itself.
residual_scale: 1.0
# The AUVs' reward (its terms the scenario's reward fields, set in overrides) x reward_scale.
reward_scale: 0.1
# Scenario fields by name (the envs' keyword arguments): the energy price the TorchRL recipe was
# tuned at (0.3 in the paper's config), and the slot's eta paid to its team at the slot's end
# (w_eta x eta x 100 s: about 25 per AUV at the heuristic's eta, 2.5 after reward_scale; 0 in the
# paper's config): the low-level reward alone stops tracking eta near the heuristic's flight.
overrides:
  energy_price_per_kj: 0.45
  team_efficiency_bonus: 100.0
# The progress weight stays the paper config's (w_p, 0.2 per metre): BenchMARL's MAPPO learns the
# flight to 0.86 of the heuristic's eta with it and to 0.56 at configs/paper-scratch.toml's 0.4
# (seed 0, docs/EXPERIMENTS.md entry 37).
