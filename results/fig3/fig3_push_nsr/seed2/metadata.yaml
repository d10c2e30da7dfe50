# nsr-bullet run metadata
git_commit: 365956e2fa1ec038f34966e16ce0c72cd2b8959a
git_dirty: false
simulator: "d1a219b462aded97"
started: 2026-12-21T23:43:30+0000
host: vm
cpu: "AMD EPYC"
cpu_count: 2
processes: 1
workers_per_process: 8
episodes_per_epoch: 400  # cycles x rollouts per worker x workers x processes
