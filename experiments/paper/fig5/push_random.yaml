# Figure 5 ablation: per-sample weights drawn from Normal(mean, std) of the NSR weights (FetchPush).
base: ../base.yaml
name: fig5_push_random
task: FetchPush
label: "random weights"
method: random
