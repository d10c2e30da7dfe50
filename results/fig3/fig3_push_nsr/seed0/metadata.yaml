# nsr-bullet run metadata
git_commit: e6a53dfeb7e67d5399f8634c1f2fdaf2356af2e2
git_dirty: false
simulator: "8a44777224f7c90d"
started: 2026-12-21T19:22:33+0000
host: vm
cpu: "AMD EPYC"
cpu_count: 2
processes: 1
workers_per_process: 8
episodes_per_epoch: 400  # cycles x rollouts per worker x workers x processes
