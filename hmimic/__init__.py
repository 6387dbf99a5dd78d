"""hmimic: humanoid locomotion by Wasserstein adversarial imitation of human motion capture."""

__version__ = "0.1.0"
