"""Model assembly: the equations of motion of the quarter, half and full models, and their modes."""
