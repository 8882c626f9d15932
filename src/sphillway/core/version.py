"""The version of sphillway (also in pyproject.toml), recorded in every results file."""
__version__ = "0.3.0"
