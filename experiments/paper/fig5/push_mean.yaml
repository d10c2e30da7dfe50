# Figure 5 ablation: every sample gets the batch mean of the NSR weights (FetchPush).
base: ../base.yaml
name: fig5_push_mean
task: FetchPush
label: "mean weights"
method: mean
