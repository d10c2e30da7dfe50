# Figure 5: NSR weights on FetchPush.
base: ../base.yaml
name: fig5_push_nsr
task: FetchPush
label: "NSR"
method: nsr
