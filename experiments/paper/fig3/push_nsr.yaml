# Figure 3: NSR on FetchPush.
base: ../base.yaml
name: fig3_push_nsr
task: FetchPush
label: "NSR"
method: nsr
