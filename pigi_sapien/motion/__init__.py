"""Motion: SAMPLE-PLAN's samplers, IK, collision checking, motion planning and time parameterisation."""
