"""Worlds: seeded scene specs, SAPIEN scenes built from them, the robot, cameras, crops, physics checks."""
