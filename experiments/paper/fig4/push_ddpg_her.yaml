# Figure 4: DDPG-HER on FetchPush.
base: ../base.yaml
name: fig4_push_ddpg_her
task: FetchPush
label: "DDPG-HER"
method: none
