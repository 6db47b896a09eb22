"""The built-in task plugins: one package per task type (spec, encoder daemon, decoder behaviour, postcondition, tests)."""
