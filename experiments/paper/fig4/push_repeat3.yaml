# Figure 4: DDPG-HER with every update repeated 3 times (120 updates per cycle) on FetchPush.
base: ../base.yaml
name: fig4_push_repeat3
task: FetchPush
label: "DDPG-HER 3x updates"
method: none
updates_per_cycle: 120
