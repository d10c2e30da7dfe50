# nsr-bullet run metadata
git_commit: 1e0de7faa535c4ed766753725276e3bde565c07e
git_dirty: false
simulator: "ed5a7c4ddb09dc49"
started: 2026-12-21T15:29:04+0000
host: vm
cpu: "AMD EPYC"
cpu_count: 2
processes: 1
workers_per_process: 8
episodes_per_epoch: 800  # cycles x rollouts per worker x workers x processes
