"""Fetching tables: the manifest of known files, download and import sources, the data directory."""
