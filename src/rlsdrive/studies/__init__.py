"""Procedures that drive runs: the comparison, UMBmark, floor calibration, the paper, stress scenarios."""
