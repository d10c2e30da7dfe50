# nsr-bullet run metadata
git_commit: 6c771e1ecf41f91b1bb25a5a967b99bd59f5a37e
git_dirty: true
simulator: "030f2cb8375e5896"
started: 2026-12-25T10:04:35+0000
host: vm
cpu: "AMD EPYC"
cpu_count: 2
processes: 1
workers_per_process: 8
episodes_per_epoch: 800  # cycles x rollouts per worker x workers x processes
