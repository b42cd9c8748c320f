# CMA-ES (the cma package) per env id (read with yaml.safe_load). Budget = generations.
# policy: auto (the first baseline whose params are optimizable, else linear) | linear | baseline:NAME.
default:
  policy: auto
  population: null   # cma's default, 4 + 3 ln(n)
  sigma0: 0.25       # fraction of each gene's range
  episodes_per_trial: 1
PAM/CyclicLeg-v2:
  policy: baseline:rectangle_wave
