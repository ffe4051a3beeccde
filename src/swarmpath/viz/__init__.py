"""Figures. Every plotting import of the project lives in this package, loaded lazily."""
