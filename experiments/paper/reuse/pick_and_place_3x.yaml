# The sample-reuse study: DDPG-HER on FetchPickAndPlace with 3x the updates (120 per cycle).
base: ../base.yaml
name: reuse_pick_and_place_3x
task: FetchPickAndPlace
label: "3x updates"
method: none
updates_per_cycle: 120
