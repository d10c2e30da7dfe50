# The sample-reuse study: DDPG-HER on FetchPickAndPlace with 2x the updates (80 per cycle).
base: ../base.yaml
name: reuse_pick_and_place_2x
task: FetchPickAndPlace
label: "2x updates"
method: none
updates_per_cycle: 80
