# The `smoke` profile: every run of a figure in a few seconds (CI checks the whole pipeline,
# not the learning): 1 worker, 1 epoch of 2 cycles of 4 updates of batch 32, 2 seeds.
seeds: 2
workers: 1
epochs: 1
cycles_per_epoch: 2
updates_per_cycle: 4
batch_size: 32
hidden_size: 32
rnd_hidden_size: 16
buffer_size: 5000
evaluation_episodes: 2
threads: 1
checkpoint_buffers: false
