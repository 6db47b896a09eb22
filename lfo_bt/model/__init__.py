"""The task model (paper Sec. III): contact states, tasks, skill parameters, postures."""
