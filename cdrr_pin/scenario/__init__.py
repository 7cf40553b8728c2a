"""Scenarios: one TOML file with every parameter of a study, its runner, the paper's study."""
