"""Outputs: files, plots, the paper's figures, claims, the reproduction report."""
