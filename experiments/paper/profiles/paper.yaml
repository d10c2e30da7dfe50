# The `paper` profile: the reference setup of base.yaml unchanged, 5 seeds as in the paper.
seeds: 5
