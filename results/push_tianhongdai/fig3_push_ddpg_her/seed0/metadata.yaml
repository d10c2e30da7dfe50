# nsr-bullet run metadata
git_commit: a0729d92f9045a0801713d20b0f5f9adcc7ad09b
git_dirty: false
simulator: "030f2cb8375e5896"
started: 2026-12-25T08:15:20+0000
host: vm
cpu: "AMD EPYC"
cpu_count: 2
processes: 1
workers_per_process: 8
episodes_per_epoch: 800  # cycles x rollouts per worker x workers x processes
