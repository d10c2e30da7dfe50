# Figure 5 ablation: per-sample weights drawn from Normal(mean, std) of the NSR weights (FetchReach).
base: ../base.yaml
name: fig5_reach_random
task: FetchReach
label: "random weights"
method: random
evaluate_every_cycle_epochs: 1  # the reference evaluates FetchReach every cycle
