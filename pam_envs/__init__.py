"""pam-envs: Gymnasium environments of robots driven by pneumatic artificial muscles.

Importing the package registers the `PAM/*` ids with Gymnasium (`import pam_envs`, then
`gymnasium.make("PAM/KneeExo-v1")`); `gymnasium.make("pam_envs:PAM/KneeExo-v1")` imports it
itself. Each id has a vector entry point: `gymnasium.make_vec(id, num_envs=N,
vectorization_mode="vector_entry_point")` steps N worlds as one batch.
"""

__version__ = "0.1.0"

# id -> (module, robot class prefix, max_episode_steps); `<prefix>Env` is the env of one world,
# `<prefix>VectorEnv` the batch (gym.make_vec's vector entry point).
ENV_SPECS = {
    "PAM/MuscleBench-v2": ("pam_envs.envs.muscle_bench", "MuscleBench", 1000),
    "PAM/CyclicLeg-v2": ("pam_envs.envs.cyclic_leg", "CyclicLeg", 1500),
    "PAM/WristOrthosis-v1": ("pam_envs.envs.wrist_orthosis", "WristOrthosis", 2000),
    "PAM/KneeExo-v1": ("pam_envs.envs.knee_exo", "KneeExo", 1000),
    "PAM/QuadrupedLeg-v1": ("pam_envs.envs.quadruped_leg", "QuadrupedLeg", 1000),
    "PAM/BipedWalk-v1": ("pam_envs.envs.biped_walk", "BipedWalk", 2200),
}
ENV_IDS = tuple(ENV_SPECS)


def register_envs() -> None:
    """Register every id with Gymnasium (idempotent)."""
    from gymnasium.envs.registration import register, registry

    for env_id, (module, prefix, max_episode_steps) in ENV_SPECS.items():
        if env_id not in registry:
            register(
                id=env_id,
                entry_point=f"{module}:{prefix}Env",
                vector_entry_point=f"{module}:{prefix}VectorEnv",
                max_episode_steps=max_episode_steps,
            )


register_envs()
