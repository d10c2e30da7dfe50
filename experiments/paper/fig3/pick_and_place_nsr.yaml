# Figure 3: NSR on FetchPickAndPlace.
base: ../base.yaml
name: fig3_pick_and_place_nsr
task: FetchPickAndPlace
label: "NSR"
method: nsr
