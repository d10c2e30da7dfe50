# The results campaign: the NSR paper's curves at the paper's protocol, held against
# the published MuJoCo curves. `nsr campaign run` runs these jobs in this order (finished runs
# are skipped, stopped ones resumed), `nsr campaign collect` copies the finished runs into
# results/<figure>/ and rewrites the tables in results/README.md (see that file).
#
# Each job: figure (the results' folder name), configs (files or folders, relative to the
# project; default experiments/paper/<figure>/), profile (experiments/paper/profiles/), seeds,
# overrides (config keys after the profile's), reference (nsr, tianhongdai or none). The format
# is described in experiments/campaign.h.
#
# Costs on a 2-core machine, one run at a time (--jobs 1): a paper-protocol run is about 1 h on a
# fast CPU (1.4 s per cycle, Sapphire Rapids) and about 3x that on a slower one; the TianhongDai
# protocol's run (twice the rollouts, 20 epochs) was 1 h 45 min on a Skylake-SP.
jobs:
  # 1. Push with TianhongDai's protocol (8 workers x 2 rollouts, 20 epochs), DDPG-HER, 3 seeds.
  #    Reference (MuJoCo, median of 5 seeds): ~0.1 at epoch 7, ~0.5 at 12, ~0.97 at 20.
  - figure: push_tianhongdai
    configs: experiments/paper/fig3/push_ddpg_her.yaml
    profile: paper
    seeds: 0-2
    overrides: {rollouts_per_worker: 2, epochs: 20}
    reference: tianhongdai

  # 2. Figure 3 at the paper's protocol: Push and PickAndPlace, NSR and DDPG-HER, 3 seeds each
  #    (12 runs); Reach (cheap) with all 5 seeds of both methods; then seeds 3 and 4 of Push and
  #    PickAndPlace.
  - figure: fig3
    configs:
      - experiments/paper/fig3/push_nsr.yaml
      - experiments/paper/fig3/push_ddpg_her.yaml
      - experiments/paper/fig3/pick_and_place_nsr.yaml
      - experiments/paper/fig3/pick_and_place_ddpg_her.yaml
    profile: paper
    seeds: 0-2
  - figure: fig3
    configs:
      - experiments/paper/fig3/reach_nsr.yaml
      - experiments/paper/fig3/reach_ddpg_her.yaml
    profile: paper
    seeds: 0-4
  - figure: fig3
    configs:
      - experiments/paper/fig3/push_nsr.yaml
      - experiments/paper/fig3/push_ddpg_her.yaml
      - experiments/paper/fig3/pick_and_place_nsr.yaml
      - experiments/paper/fig3/pick_and_place_ddpg_her.yaml
    profile: paper
    seeds: 3-4

  # 3. Figure 4 (Push: DDPG-HER with 3x the updates), Figure 5 (mean and random weights) and the
  #    sample-reuse study (PickAndPlace 1x/2x/3x/5x), 3 seeds first. Figure 4's NSR and DDPG-HER
  #    runs are the same settings as Figure 3's Push runs under other names: they run again.
  - figure: fig4
    profile: paper
    seeds: 0-2
  - figure: fig5
    profile: paper
    seeds: 0-2
  - figure: reuse
    profile: paper
    seeds: 0-2

  # 4. The quick profile (2 workers x 2 rollouts, 40 epochs): do its curves show the methods apart?
  - figure: fig3_quick
    configs: experiments/paper/fig3
    profile: quick
    seeds: 0-2
    reference: none
