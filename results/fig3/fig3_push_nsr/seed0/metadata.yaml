# nsr-bullet run metadata
git_commit: 54accdb39db7619ebe4c27b228e4ab63eca81164  # the commit nsr was built from
git_dirty: false
source_commit: 9a592bbc8e86d9a681e4f7650e1c892e0ca879b9  # the source tree's at the start: not this build's
source_dirty: true
simulator: "030f2cb8375e5896"
started: 2026-12-25T12:56:33+0000
host: vm
cpu: "AMD EPYC"
cpu_count: 2
processes: 1
workers_per_process: 8
episodes_per_epoch: 400  # cycles x rollouts per worker x workers x processes
