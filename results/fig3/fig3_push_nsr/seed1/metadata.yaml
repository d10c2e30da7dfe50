# nsr-bullet run metadata
git_commit: 8ff74069f164da132150743438349cb0e9263038
git_dirty: false
simulator: "319712b6e41146b2"
started: 2026-12-21T21:11:39+0000
host: vm
cpu: "AMD EPYC"
cpu_count: 2
processes: 1
workers_per_process: 8
episodes_per_epoch: 400  # cycles x rollouts per worker x workers x processes
