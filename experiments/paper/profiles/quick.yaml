# The `quick` profile: a workstation afternoon. 2 workers with 2 rollouts each per cycle (the
# TianhongDai protocol's episodes per worker), 10 epochs x 50 cycles x 40 updates of batch 256,
# 3 seeds, on 2 threads.
seeds: 3
workers: 2
rollouts_per_worker: 2
epochs: 10
threads: 2
