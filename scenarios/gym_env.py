"""``import scenarios.gym_env`` registers ``bahis/Dialogue-v0`` with Gymnasium.

The environment lives in `scenarios.experiment.gym_env`; this short name is the one users
write (``import scenarios.gym_env`` then ``gymnasium.make("bahis/Dialogue-v0")``).
"""

from scenarios.experiment.gym_env import (
    ENV_ID,
    DialogueEnv,
    DialogueEnvConfig,
    DialogueEnvError,
    SimulatedWorld,
    play,
    register,
)

__all__ = ["ENV_ID", "DialogueEnv", "DialogueEnvConfig", "DialogueEnvError", "SimulatedWorld",
           "play", "register"]
