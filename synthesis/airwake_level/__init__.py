"""The airwake_level recipe (see recipe.py and README.md)."""
