"""The sas_in_the_loop recipe (see recipe.py and README.md)."""
