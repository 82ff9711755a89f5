"""The FMU runtime: one instance of an FMU (FMI 2 or 3, Co-Simulation) and its step loop, a Model Exchange master, the actuators, the packaged resources, parameters and profiles."""
