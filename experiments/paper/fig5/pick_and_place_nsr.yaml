# Figure 5: NSR weights on FetchPickAndPlace.
base: ../base.yaml
name: fig5_pick_and_place_nsr
task: FetchPickAndPlace
label: "NSR"
method: nsr
