"""Closed-loop scenarios (a kinematic loop for now; MuJoCo worlds come next)."""
