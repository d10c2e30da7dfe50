# The `quick` profile: a workstation afternoon. 2 workers with 2 rollouts each per cycle (the
# TianhongDai protocol's episodes per worker), 40 epochs x 50 cycles x 40 updates of batch 256,
# 3 seeds, on 2 threads.
#
# Measured on a 2-core AMD EPYC (FetchPush, DDPG-HER, seed 0, 0.48 s per cycle): with 10 epochs
# (3 min 39 s a run) the success stayed at 0-0.10, the random policy's level (NSR the same);
# with 40 epochs (16 min a run) it reaches 0.25 at epoch 20, 0.45 at epoch 30 and 0.80-0.85 over
# epochs 36-39. Figure 3 at this profile (3 tasks x 2 methods x 3 seeds) is then about 4 h.
# Whether an afternoon shows NSR and DDPG-HER apart is the campaign's quick-profile job.
seeds: 3
workers: 2
rollouts_per_worker: 2
epochs: 40
threads: 2
