# PPO hyperparameters per env id (rl-zoo3 style; read with yaml.safe_load). `default` applies to
# every env; an env's entry overrides it. Keys: see pam_envs/training/rl.py; the rest go to
# stable_baselines3.PPO. Observations are in SI units (Pa, N, m): VecNormalize is on everywhere.
# The n_envs worlds step together in one batch (pam_envs.sb3): many worlds, short rollouts per
# world and large minibatches (rl-zoo3's many-env MuJoCo settings as the starting point).
default:
  policy: MlpPolicy
  n_envs: 32
  nthread: 0    # threads stepping the worlds (0: all cores, while the learner's one waits)
  normalize: {norm_obs: true, norm_reward: true}  # VecNormalize; its gamma is the algorithm's
  n_steps: 128  # per world: rollouts of 4096 env steps
  batch_size: 512
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64]}
# Tuned: `pam-envs tune --env PAM/CyclicLeg-v2 --algo ppo --trials 12 --budget 150000` (seed 0,
# 8 tuning seeds of the training side): trial 8 of 12, f 0.486 on them (the other trials
# 0.21-0.45). The return is the trial's f (Tomori2018 eq. 4-6), earned over 1500 steps.
PAM/CyclicLeg-v2:
  n_steps: 256
  batch_size: 256
  n_epochs: 20
  learning_rate: 8.145644301974573e-05
  gamma: 0.98
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 1.3950645531227023e-05
  policy_kwargs: {net_arch: [256, 256]}
