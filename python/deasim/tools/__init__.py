"""The tools: film identification (fit), frame design, sweeps, benchmarks, co-simulation with a second FMU."""
