"""biped_hill: running gaits of a muscle-actuated 5-link planar biped, on Pinocchio."""

__version__ = "0.1.0"
