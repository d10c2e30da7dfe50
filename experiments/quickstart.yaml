# The quickstart (the README's main job): FetchReach with NSR on two cores in about a minute.
# 2 workers with 2 rollouts each per cycle, 8 epochs x 10 cycles x 40 updates of batch 256,
# evaluated after every cycle of the first epoch and after every epoch (20 episodes).
name: quickstart
task: FetchReach
method: nsr
seed: 0
workers: 2
rollouts_per_worker: 2
epochs: 8
cycles_per_epoch: 10
updates_per_cycle: 40
batch_size: 256
evaluate_every_cycle_epochs: 1
threads: 2
# One evaluation video at the end: runs/quickstart/seed0/videos/rl-video-episode-320.mp4
video_every_epochs: 8
