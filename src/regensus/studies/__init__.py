"""The paper's analyses, built on the models and solvers (no physics derived here)."""
