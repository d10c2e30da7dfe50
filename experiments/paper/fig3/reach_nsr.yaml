# Figure 3: NSR on FetchReach.
base: ../base.yaml
name: fig3_reach_nsr
task: FetchReach
label: "NSR"
method: nsr
evaluate_every_cycle_epochs: 1  # the reference evaluates FetchReach every cycle
