# The GA of Tomori2018 §4.2 / Table 2 per env id (read with yaml.safe_load).
# policy: auto (the first baseline whose params are optimizable, else linear) | linear | baseline:NAME.
# Budget (`--budget`) = generations (Table 2: 18).
default:
  policy: auto
  population: 12         # Tomori2018 Table 2
  crossover_rate: 0.5    # Tomori2018 §4.2 step 6
  mutation_rate: 0.1     # Tomori2018 §4.2 step 6
  episodes_per_trial: 1  # Tomori2018 §5.2: each gene driven once, 15 s
PAM/CyclicLeg-v2:
  policy: baseline:rectangle_wave  # the paper's genes: omega, phi of each PAM's rectangle wave
