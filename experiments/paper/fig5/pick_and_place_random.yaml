# Figure 5 ablation: per-sample weights drawn from Normal(mean, std) of the NSR weights (FetchPickAndPlace).
base: ../base.yaml
name: fig5_pick_and_place_random
task: FetchPickAndPlace
label: "random weights"
method: random
