# The NSR reference protocol (ppksigs/NSR_DDPG_HER_for_manipulation, launched with
# `mpirun -np 8`): 8 workers with 1 rollout each per cycle, 50 epochs x 50 cycles x 40 updates of
# batch 256, 10 evaluation episodes per worker, reset rejection 0.02. The figure configs include
# this file; the profiles (profiles/*.yaml) scale it down for CI and workstations.
workers: 8
rollouts_per_worker: 1
epochs: 50
cycles_per_epoch: 50
updates_per_cycle: 40
batch_size: 256
buffer_size: 700000
evaluation_episodes: 10
reset_rejection: 0.02
threads: 2
checkpoint_every_epochs: 1
