"""V2A-Sim: datasets, command line, the MuJoCo twin and evaluation."""
