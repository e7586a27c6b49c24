"""Checking a plan after it is made: re-verifying its certificate and validating it by Monte Carlo.

Modules: ``verify`` (:func:`deltalane.verify`, the Rust re-verification of a
saved plan against its scenario), ``montecarlo`` (:func:`deltalane.validate`,
the Rust Monte Carlo validator), ``sweep`` (the model-level Δ sweep: plan and
validate for each Δ).
"""
