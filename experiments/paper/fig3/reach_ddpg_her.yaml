# Figure 3: DDPG-HER (the baseline) on FetchReach.
base: ../base.yaml
name: fig3_reach_ddpg_her
task: FetchReach
label: "DDPG-HER"
method: none
evaluate_every_cycle_epochs: 1  # the reference evaluates FetchReach every cycle
