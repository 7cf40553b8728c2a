"""Scenarios: one TOML file with every parameter of a study, its runner and the paper's reproduction."""
