"""Conversions between table formats: one file or a batch, tabulation of analytic materials, and the
LANL/Stewart <-> SWIFT conversions. Units stay SI (kg/m^3, K, J/kg, Pa, m/s, J/K/kg)."""
