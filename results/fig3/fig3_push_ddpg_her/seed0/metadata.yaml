# nsr-bullet run metadata
git_commit: cd46f9c9545648238c96522c427e3f8945a0b83d
git_dirty: false
simulator: "030f2cb8375e5896"
started: 2026-12-22T01:16:20+0000
host: vm
cpu: "AMD EPYC"
cpu_count: 2
processes: 1
workers_per_process: 8
episodes_per_epoch: 400  # cycles x rollouts per worker x workers x processes
