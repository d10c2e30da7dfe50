# The sample-reuse study: DDPG-HER on FetchPickAndPlace with 5x the updates (200 per cycle).
base: ../base.yaml
name: reuse_pick_and_place_5x
task: FetchPickAndPlace
label: "5x updates"
method: none
updates_per_cycle: 200
