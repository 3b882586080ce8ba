"""The task_matrix recipe (see recipe.py and README.md)."""
