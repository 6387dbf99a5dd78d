"""Kinematic trees, rotations, forward kinematics and primitive-skeleton binding."""
