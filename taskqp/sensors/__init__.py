"""Sensors: a ray-cast depth sensor for MuJoCo scenes."""

from .depth import NOISE_MODELS, DepthFrame, DepthSensor, Intrinsics, Noise

__all__ = ["NOISE_MODELS", "DepthFrame", "DepthSensor", "Intrinsics", "Noise"]
