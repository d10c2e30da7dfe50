# The sample-reuse study: DDPG-HER on FetchPickAndPlace with 1x the updates (40 per cycle).
base: ../base.yaml
name: reuse_pick_and_place_1x
task: FetchPickAndPlace
label: "1x updates"
method: none
updates_per_cycle: 40
