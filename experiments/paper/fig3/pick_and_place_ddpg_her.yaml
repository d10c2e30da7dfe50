# Figure 3: DDPG-HER (the baseline) on FetchPickAndPlace.
base: ../base.yaml
name: fig3_pick_and_place_ddpg_her
task: FetchPickAndPlace
label: "DDPG-HER"
method: none
