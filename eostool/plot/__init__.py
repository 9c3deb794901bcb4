"""Figures of EoS tables (matplotlib is imported only here) and the data they draw."""
