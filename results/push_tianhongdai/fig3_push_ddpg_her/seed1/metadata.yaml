# nsr-bullet run metadata
git_commit: 074f1cf0eb88b155814fd45041af59b11b5e7241
git_dirty: false
simulator: "e5073e3e1d04a1b8"
started: 2026-12-21T17:22:58+0000
host: vm
cpu: "AMD EPYC"
cpu_count: 2
processes: 1
workers_per_process: 8
episodes_per_epoch: 800  # cycles x rollouts per worker x workers x processes
