# Figure 3: DDPG-HER (the baseline) on FetchPush.
base: ../base.yaml
name: fig3_push_ddpg_her
task: FetchPush
label: "DDPG-HER"
method: none
