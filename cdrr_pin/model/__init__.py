"""The arm: a Pinocchio model with a hand frame and cables."""

from cdrr_pin.model.robot import CableRobot, load_pinocchio_model, load_robot

__all__ = ["CableRobot", "load_pinocchio_model", "load_robot"]
