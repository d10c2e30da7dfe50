# Figure 5 ablation: every sample gets the batch mean of the NSR weights (FetchReach).
base: ../base.yaml
name: fig5_reach_mean
task: FetchReach
label: "mean weights"
method: mean
evaluate_every_cycle_epochs: 1  # the reference evaluates FetchReach every cycle
