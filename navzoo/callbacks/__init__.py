"""SB3 callbacks: episode metrics and SPS logging, checkpoint pruning."""

from navzoo.callbacks.checkpoint import RunCheckpointCallback, latest_checkpoint
from navzoo.callbacks.metrics import EpisodeMetricsCallback

__all__ = ["EpisodeMetricsCallback", "RunCheckpointCallback", "latest_checkpoint"]
