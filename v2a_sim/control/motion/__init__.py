"""The rig: motion with contact monitoring and time limits (rig), and the shared preconditions (guards)."""
