# Figure 5 ablation: every sample gets the batch mean of the NSR weights (FetchPickAndPlace).
base: ../base.yaml
name: fig5_pick_and_place_mean
task: FetchPickAndPlace
label: "mean weights"
method: mean
