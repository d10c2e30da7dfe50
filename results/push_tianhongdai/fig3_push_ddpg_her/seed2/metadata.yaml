# nsr-bullet run metadata
git_commit: 9baa98f08a694c16148f8a5f387d80af3eaa43dd
git_dirty: false
simulator: "4cf67856ac08b197"
started: 2026-12-21T18:15:43+0000
host: vm
cpu: "AMD EPYC"
cpu_count: 2
processes: 1
workers_per_process: 8
episodes_per_epoch: 800  # cycles x rollouts per worker x workers x processes
