batch_size: 256
clip_range: 0.2
ent_coef: 1.3950645531227023e-05
gae_lambda: 0.95
gamma: 0.98
learning_rate: 8.145644301974573e-05
n_envs: 32
n_epochs: 20
n_steps: 256
normalize:
  norm_obs: true
  norm_reward: true
nthread: 0
policy: MlpPolicy
policy_kwargs:
  net_arch:
  - 256
  - 256
