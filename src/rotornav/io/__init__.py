"""Files of runs and of other tools: run folders, logs, trajectories."""
