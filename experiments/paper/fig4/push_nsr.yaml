# Figure 4: NSR on FetchPush.
base: ../base.yaml
name: fig4_push_nsr
task: FetchPush
label: "NSR"
method: nsr
