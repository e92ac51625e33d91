"""Planning: the methods (greedy, whole-path, rescue), their cost, IK and the run."""
