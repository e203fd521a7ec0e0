"""Energy: wind resources, annual energy production and the assessment of a system."""
