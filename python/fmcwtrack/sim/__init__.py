"""Scenario simulation: raw ADC cubes (sim.adc) and point-level streams, with ground truth."""
