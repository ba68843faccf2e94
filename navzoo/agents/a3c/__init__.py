"""GRU-A3C and A3C: asynchronous advantage actor-critic on CPU worker processes."""

from navzoo.agents.a3c.agent import A3C, GRUA3C, WorkerError
from navzoo.agents.a3c.config import A3CConfig
from navzoo.agents.a3c.model import ActorCritic
from navzoo.agents.a3c.shared_adam import SharedAdam

__all__ = ["A3C", "GRUA3C", "WorkerError", "A3CConfig", "ActorCritic", "SharedAdam"]
